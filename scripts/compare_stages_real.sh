#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The stage table of docs/quality.md ("Every stage, one run"): on the real validation (the 13 TUM multi-view scenes,
# poses registered; never trained on, no label used by any stage), in one run of scripts/compare_fused_real.sh:
# the defaults; the same maps with the network's removed (the sweeps and the per-pixel choice alone, re-filtered);
# the network with its photometric refinement and no sweep candidates; the network alone; one plane sweep; and the
# defaults with each other weights or statistics named below. F at 2 / 5 / 10 cm and per-pixel depth in the tables it
# prints (OUT/fused_real_table.md, OUT/pixel_real_table.md); seconds a view of whole patch_match_stereo runs.
# Usage: scripts/compare_stages_real.sh [OUT]     (about 25 minutes on a quiet 2-core machine)
#        OTHER_WEIGHTS: "name|weights file|options" rows of the defaults with other weights, ';'-separated.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-stages_real_comparison}
export WITHOUT_NETWORK=1
export VARIANT="network + refinement|--PatchMatchStereo.sweep_candidate 0"
export VARIANT2="network alone|--PhotometricRefinement.rounds 0 --PatchMatchStereo.sweep_candidate 0"
k=3
IFS=';' read -r -a others <<< "${OTHER_WEIGHTS:-}"
for other in "${others[@]}"; do
  [[ -n $other ]] || continue
  IFS='|' read -r name file options <<< "$other"
  export "VARIANT$k=$name|--PointMVSNet.weights_path $file $options"
  k=$((k + 1))
done
exec bash scripts/compare_fused_real.sh "$OUT"
