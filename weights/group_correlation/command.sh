#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The coarse cost as group-wise correlation (docs/training.md, "A cost that does not learn the renderer"): the
# shipped network's tensors where they fit, the two first layers of the volume U-Net initialised, trained on
# rendered scenes only with the shipped recipe's last phase (docs/training.md), the coarse stage alone for 10
# epochs of 100 steps, then end to end; the real validation (16 TUM views) after every epoch.
# Resumes runs/group_correlation/checkpoint.pmvs, else the committed checkpoint here.
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}
OUTPUT=runs/group_correlation
mkdir -p "$OUTPUT"
if [[ ! -f $OUTPUT/checkpoint.pmvs && -f weights/group_correlation/checkpoint.pmvs ]]; then
  cp weights/group_correlation/{checkpoint.pmvs,training_log.csv,real_validation.csv} "$OUTPUT/"
fi
source scripts/recipe_last_phase.sh
exec $BIN train --output_path "$OUTPUT" \
  --Train.init_weights weights/point_mvsnet.weights --Train.init_weights_matching_only 1 \
  --Train.coarse_cost group_correlation --Train.correlation_groups 8 \
  --Train.learning_rate 5e-4 --Train.coarse_only_epochs 10 \
  "${LAST_PHASE_OPTIONS[@]}" "$@"
