#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Photometric self-supervision on the Middlebury temple ring alone (16 real photographs with precisely calibrated
# cameras, no labels): the same loss and recipe as weights/photometric/command.sh, without the real training
# scenes, whose poses are off by a few pixels (docs/training.md, "Photometric self-supervision"). No research-only
# data. Resumes runs/photometric_temple/checkpoint.pmvs, else the committed checkpoint here.
set -euo pipefail
cd "$(dirname "$0")/../.."
WORKSPACES=runs/temple/dense exec bash scripts/train_on_real_workspaces.sh runs/photometric_temple \
  weights/photometric_temple --Train.workspace_labels none --Train.photometric_smoothness 1e-3
