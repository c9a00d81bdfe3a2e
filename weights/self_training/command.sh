#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Self-training on real photographs without ground truth (docs/training.md, "Self-training on confirmed depths"): the
# geometric maps of the product's default patch_match_stereo on the real training scenes and the temple ring (the
# depths most sources confirm) are the labels; the recipe is scripts/train_on_real_workspaces.sh's.
# Resumes runs/self_training/checkpoint.pmvs, else the committed checkpoint here.
set -euo pipefail
cd "$(dirname "$0")/../.."
exec bash scripts/train_on_real_workspaces.sh runs/self_training weights/self_training --Train.workspace_labels geometric
