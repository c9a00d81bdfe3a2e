#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The filter table of docs/quality.md ("Filters on real images"): re-filters the maps of a compare_fused_real.sh run
# (every candidate the run wrote) with each setting below (`geometric_filter`), fuses them with `colmap stereo_fusion`
# and scores them against that run's seen surface at 2, 5 and 10 cm; prints per setting the F-scores pooled over
# the scenes (precision weighted by fused points, recall by ground-truth points).
# Usage: scripts/compare_fused_real.sh RUN_DIR          (the defaults write no confidence-filtered maps)
#        scripts/compare_filters_real.sh RUN_DIR        (writes RUN_DIR/filters.tsv)
#        CONFIGS_FILE: settings to try instead of the list below, one "name|options" a line;
#        METHODS: the method folders re-filtered (default "network plane_sweep_NCC").
set -uo pipefail
RUN=${1:?usage: $0 RUN_DIR (a compare_fused_real.sh output folder)}
cd "$(dirname "$0")/.."
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}  # BIN=copy: a binary a rebuild does not replace mid-run
export QT_QPA_PLATFORM=offscreen
OUT=$RUN/filters.tsv
: > "$OUT"
# name|options: the settings of the table, each against today's other defaults.
CONFIGS=(
  "1src_2pct|--GeometricFilter.max_relative_depth_error 0.02 --GeometricFilter.many_sources_min_num_consistent 1"
  "1src_1pct|--GeometricFilter.max_relative_depth_error 0.01 --GeometricFilter.many_sources_min_num_consistent 1"
  "2of4plus_2pct|--GeometricFilter.max_relative_depth_error 0.02 --GeometricFilter.many_sources_min_num_consistent 2"
  "2of4plus_1pct|--GeometricFilter.max_relative_depth_error 0.01 --GeometricFilter.many_sources_min_num_consistent 2"
  "colmap_2src_1pct|--GeometricFilter.max_relative_depth_error 0.01 --GeometricFilter.min_num_consistent 2"
  "1src_1pct_0.5px|--GeometricFilter.max_relative_depth_error 0.01 --GeometricFilter.many_sources_min_num_consistent 1 --GeometricFilter.max_reprojection_error 0.5"
  "confidence_0.2,0.1|--PhotometricFilter.enable 1 --PhotometricFilter.min_confidence 0.2,0.1"
)
if [[ -n ${CONFIGS_FILE:-} ]]; then
  mapfile -t CONFIGS < <(grep -v '^ *\(#\|$\)' "$CONFIGS_FILE")
fi
read -r -a METHOD_DIRS <<< "${METHODS:-network plane_sweep_NCC}"
for scene in "$RUN"/scene_*; do
  gt=$scene/gt/fused.ply
  [[ -f $gt ]] || continue
  for method in "${METHOD_DIRS[@]}"; do
    ws=$scene/$method
    [[ -d $ws/stereo ]] || continue
    for config in "${CONFIGS[@]}"; do
      name=${config%%|*}
      read -r -a options <<< "${config#*|}"
      $BIN geometric_filter --workspace_path "$ws" "${options[@]}" > "$ws/filter_$name.log" 2>&1 || { echo "filter failed: $ws $name"; continue; }
      colmap stereo_fusion --workspace_path "$ws" --input_type geometric --output_path "$ws/fused_$name.ply" \
        --StereoFusion.min_num_pixels 2 > "$ws/fusion_$name.log" 2>&1 || { echo "fusion failed: $ws $name"; continue; }
      points=$(awk '/^element vertex/ { print $3; exit }' "$ws/fused_$name.ply")
      gtpoints=$(awk '/^element vertex/ { print $3; exit }' "$gt")
      row="$(basename "$scene")\t$(basename "$ws")\t$name\t$points\t$gtpoints"
      for t in 0.02 0.05 0.10; do
        if [[ ${points:-0} -gt 0 ]]; then
          r=$($BIN evaluate_cloud --input_path "$ws/fused_$name.ply" --gt_cloud_path "$gt" --threshold $t 2>/dev/null |
              awk '$1 == "precision" { p = $2 } $1 == "recall" { r = $2 } END { printf "%s\t%s", p, r }')
        else r="0\t0"; fi
        row+="\t$r"
      done
      echo -e "$row" >> "$OUT"
      echo -e "$row"
    done
  done
done
# pooled over scenes: precision weighted by points, recall by gt points
python3 - "$OUT" <<'PY'
import sys, collections
rows=[l.rstrip('\n').split('\t') for l in open(sys.argv[1]) if l.strip()]
agg=collections.OrderedDict()
for r in rows:
    key=(r[1], r[2]); pts=float(r[3]); gt=float(r[4])
    a=agg.setdefault(key, [0,0,[0]*3,[0]*3,0])
    a[0]+=pts; a[1]+=gt; a[4]+=1
    for k in range(3):
        a[2][k]+=float(r[5+2*k])*pts; a[3][k]+=float(r[6+2*k])*gt
print("| method | filter | scenes | points | F@2cm | F@5cm | F@10cm | P@2cm | R@2cm |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
for (m,c),a in agg.items():
    f=[]
    for k in range(3):
        p=a[2][k]/a[0] if a[0] else 0; r=a[3][k]/a[1] if a[1] else 0
        f.append((2*p*r/(p+r) if p+r else 0, p, r))
    print(f"| {m} | {c} | {a[4]} | {int(a[0])} | {f[0][0]:.1f} | {f[1][0]:.1f} | {f[2][0]:.1f} | {f[0][1]:.1f} | {f[0][2]:.1f} |")
PY
