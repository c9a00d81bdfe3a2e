#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The stage table of docs/quality.md ("Every stage, one run") and the README: on the real validation (the 13 TUM
# multi-view scenes, poses registered; never trained on, no label used by any stage), one run of
# `colmap_pointmvsnet_research compare_fused`: the defaults; the same maps with the network's removed (the sweeps and
# the per-pixel choice alone, re-filtered); the network with its photometric refinement and no sweep candidates; the
# network alone; the defaults and the fast preset with every stage at the maps' size (working_scale 1); the fast
# preset; one plane sweep; the defaults with each other weights named below; and any further variants. It prints
# and writes OUT/summary_table.md (F at 2 / 5 / 10 cm, per-pixel depth), OUT/fused_real_table.md (per scene) and
# OUT/pixel_real_table.md.
# Usage: scripts/compare_stages_real.sh [OUT]     (about 20 minutes on a quiet 2-core machine)
#        OTHER_WEIGHTS: "name|weights file|options" rows of the defaults with other weights, ';'-separated.
#        EXTRA_VARIANTS: "name|options" further rows, ';'-separated.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-stages_real_comparison}
RESEARCH_BIN=${RESEARCH_BIN:-build/pointmvsnet/research/commands/colmap_pointmvsnet_research}
variants=(--Comparison.variant "network + refinement|--PatchMatchStereo.sweep_candidate 0"
          --Comparison.variant "network alone|--PhotometricRefinement.rounds 0 --PatchMatchStereo.sweep_candidate 0"
          --Comparison.variant "defaults, every stage at the maps' size|--PointMVSNet.working_scale 1 --PlaneSweep.working_scale 1"
          --Comparison.variant "fast preset|--PatchMatchStereo.preset fast"
          --Comparison.variant "fast preset, its sweeps at the maps' size|--PatchMatchStereo.preset fast --PlaneSweep.working_scale 1")
IFS=';' read -r -a others <<< "${OTHER_WEIGHTS:-}"
for other in "${others[@]}"; do
  [[ -n $other ]] || continue
  IFS='|' read -r name file options <<< "$other"
  variants+=(--Comparison.variant "$name|--PointMVSNet.weights_path $file $options")
done
IFS=';' read -r -a extras <<< "${EXTRA_VARIANTS:-}"
for extra in "${extras[@]}"; do
  [[ -n $extra ]] && variants+=(--Comparison.variant "$extra")
done
exec "$RESEARCH_BIN" compare_fused --output_path "$OUT" --Comparison.without_network 1 "${variants[@]}"
