#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Converts a Middlebury multi-view stereo folder (images + <name>_par.txt: "img k11..k33 r11..r33 t1 t2 t3",
# projection K [R t]) into the scene layout of scripts/sparse_from_known_poses.sh: images/ and a COLMAP text
# model sparse/ with one PINHOLE camera and the known poses (no 3D points yet).
# Usage: scripts/middlebury_to_scene.sh DATA_DIR OUT_DIR
set -euo pipefail
[[ $# -eq 2 ]] || { echo "Usage: $0 DATA_DIR OUT_DIR" >&2; exit 2; }
DATA=${1%/}
OUT=${2%/}
PAR=$(ls "$DATA"/*_par.txt 2>/dev/null | head -1)
[[ -n "$PAR" ]] || { echo "ERROR: $DATA: no *_par.txt camera file" >&2; exit 1; }
mkdir -p "$OUT/images" "$OUT/sparse"
WIDTH= HEIGHT=
first=$(awk 'NR == 2 { print $1 }' "$PAR")
read -r WIDTH HEIGHT < <(file "$DATA/$first" | sed -n 's/.*, \([0-9]*\) x \([0-9]*\),.*/\1 \2/p')
[[ -n "$WIDTH" ]] || { echo "ERROR: cannot read the size of $DATA/$first" >&2; exit 1; }
awk -v w="$WIDTH" -v h="$HEIGHT" -v out="$OUT" -v par="$PAR" '
  NR == 1 { next }
  NF != 22 { printf "ERROR: %s: line %d: expected 22 fields, got %d\n", par, NR, NF > "/dev/stderr"; exit 1 }
  {
    if (NR == 2) { fx = $2; fy = $6; cx = $4; cy = $7 }
    else if ($2 != fx || $6 != fy || $4 != cx || $7 != cy) {
      printf "ERROR: %s: line %d: intrinsics differ between images (one camera expected)\n", par, NR > "/dev/stderr"; exit 1
    }
    r11 = $11; r12 = $12; r13 = $13; r21 = $14; r22 = $15; r23 = $16; r31 = $17; r32 = $18; r33 = $19
    # Rotation matrix to a unit quaternion (w, x, y, z), the numerically stable branch for each case.
    tr = r11 + r22 + r33
    if (tr > 0) { s = sqrt(tr + 1) * 2; qw = s / 4; qx = (r32 - r23) / s; qy = (r13 - r31) / s; qz = (r21 - r12) / s }
    else if (r11 > r22 && r11 > r33) { s = sqrt(1 + r11 - r22 - r33) * 2; qw = (r32 - r23) / s; qx = s / 4; qy = (r12 + r21) / s; qz = (r13 + r31) / s }
    else if (r22 > r33) { s = sqrt(1 + r22 - r11 - r33) * 2; qw = (r13 - r31) / s; qx = (r12 + r21) / s; qy = s / 4; qz = (r23 + r32) / s }
    else { s = sqrt(1 + r33 - r11 - r22) * 2; qw = (r21 - r12) / s; qx = (r13 + r31) / s; qy = (r23 + r32) / s; qz = s / 4 }
    if (qw < 0) { qw = -qw; qx = -qx; qy = -qy; qz = -qz }
    n++
    printf "%d %.17g %.17g %.17g %.17g %s %s %s 1 %s\n\n", n, qw, qx, qy, qz, $20, $21, $22, $1 > (out "/sparse/images.txt")
  }
  END { printf "1 PINHOLE %d %d %s %s %s %s\n", w, h, fx, fy, cx, cy > (out "/sparse/cameras.txt") }
' "$PAR"
: > "$OUT/sparse/points3D.txt"
awk 'NR > 1 { print $1 }' "$PAR" | while read -r name; do cp "$DATA/$name" "$OUT/images/$name"; done
echo "Wrote $OUT: $(ls "$OUT/images" | wc -l) images, camera $(cat "$OUT/sparse/cameras.txt")"
