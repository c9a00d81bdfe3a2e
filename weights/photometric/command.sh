#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Photometric self-supervision on real photographs, no label of any kind (docs/training.md, "Photometric
# self-supervision"): the views of the real training workspaces and of the temple ring (their depth maps are not
# read), each source warped into the reference through the predicted depth; SSIM + L1 of the best source per pixel
# and an edge-aware smoothness term. The recipe is scripts/train_on_real_workspaces.sh's.
# Resumes runs/photometric/checkpoint.pmvs, else the committed checkpoint here.
set -euo pipefail
cd "$(dirname "$0")/../.."
exec bash scripts/train_on_real_workspaces.sh runs/photometric weights/photometric \
  --Train.workspace_labels none --Train.photometric_smoothness 1e-3
