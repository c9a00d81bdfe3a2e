#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Sparse points the way users get them, for a rendered scene with known cameras:
#   COLMAP SIFT features (CPU) on SCENE_DIR/images with the known PINHOLE intrinsics, exhaustive matching,
#   point_triangulator with the exact poses of SCENE_DIR/sparse (poses and intrinsics held fixed), then
#   image_undistorter into DENSE_OUT, a COLMAP dense workspace; SCENE_DIR/gt is copied to DENSE_OUT/gt
#   (image names are unchanged, so gt/depth_maps/<name>.bin still matches DENSE_OUT/images/<name>).
#
# Usage: scripts/sparse_from_known_poses.sh SCENE_DIR DENSE_OUT
# Environment: COLMAP (default: colmap), NUM_THREADS (default: -1 = all cores), SIFT_MAX_NUM_FEATURES
# (default 8192, COLMAP's; fewer makes exhaustive matching much faster).
# Needs: colmap (3.8 checked), sqlite3. The database and the triangulated model stay in DENSE_OUT/sfm/.
# Image names must not contain spaces (the known-pose model is rewritten with awk).
set -euo pipefail

# All in a function: bash then reads the whole file before running, so editing it mid-run is harmless.
main() {
  if [[ $# -ne 2 ]]; then
    echo "Usage: $0 SCENE_DIR DENSE_OUT" >&2
    exit 2
  fi
  SCENE_DIR=${1%/}
  DENSE_OUT=${2%/}
  COLMAP=${COLMAP:-colmap}
  NUM_THREADS=${NUM_THREADS:--1}
  SIFT_MAX_NUM_FEATURES=${SIFT_MAX_NUM_FEATURES:-8192}
  # COLMAP's Qt parts must not look for a display.
  export QT_QPA_PLATFORM=${QT_QPA_PLATFORM:-offscreen}

  die() { echo "ERROR: $*" >&2; exit 1; }
  [[ "$(realpath -m "$SCENE_DIR")" != "$(realpath -m "$DENSE_OUT")" ]] || die "DENSE_OUT must differ from SCENE_DIR"
  command -v "$COLMAP" > /dev/null || die "colmap not found (set COLMAP=/path/to/colmap)"
  command -v sqlite3 > /dev/null || die "sqlite3 not found (apt-get install sqlite3)"
  [[ -d "$SCENE_DIR/images" ]] || die "$SCENE_DIR/images: no such folder (expected a rendered scene)"
  [[ -f "$SCENE_DIR/sparse/cameras.txt" && -f "$SCENE_DIR/sparse/images.txt" ]] ||
    die "$SCENE_DIR/sparse: needs cameras.txt and images.txt (the known poses)"

  # The one PINHOLE camera of the scene.
  read -r CAMERA_LINES CAMERA_MODEL WIDTH HEIGHT FX FY CX CY < <(
    awk '!/^#/ && NF { n++; if (n == 1) { m = $2; w = $3; h = $4; fx = $5; fy = $6; cx = $7; cy = $8 } }
         END { print n + 0, m, w, h, fx, fy, cx, cy }' "$SCENE_DIR/sparse/cameras.txt")
  [[ "$CAMERA_LINES" == 1 ]] || die "$SCENE_DIR/sparse/cameras.txt: expected exactly one camera, found $CAMERA_LINES"
  [[ "$CAMERA_MODEL" == PINHOLE ]] || die "$SCENE_DIR/sparse/cameras.txt: expected a PINHOLE camera, found $CAMERA_MODEL"

  SFM="$DENSE_OUT/sfm"
  DATABASE="$SFM/database.db"
  mkdir -p "$SFM"
  rm -f "$DATABASE"
  rm -rf "$SFM/known_poses" "$SFM/triangulated"
  mkdir -p "$SFM/known_poses" "$SFM/triangulated"
  START=$SECONDS
  elapsed() { echo $((SECONDS - START)); }

  echo "== feature_extractor (SIFT on CPU, PINHOLE $FX,$FY,$CX,$CY)"
  "$COLMAP" feature_extractor \
    --database_path "$DATABASE" \
    --image_path "$SCENE_DIR/images" \
    --ImageReader.single_camera 1 \
    --ImageReader.camera_model PINHOLE \
    --ImageReader.camera_params "$FX,$FY,$CX,$CY" \
    --SiftExtraction.use_gpu 0 \
    --SiftExtraction.max_num_features "$SIFT_MAX_NUM_FEATURES" \
    --SiftExtraction.num_threads "$NUM_THREADS" > "$SFM/feature_extractor.log" 2>&1 ||
    { tail -20 "$SFM/feature_extractor.log" >&2; die "feature_extractor failed (log: $SFM/feature_extractor.log)"; }
  echo "   done after $(elapsed) s"

  echo "== exhaustive_matcher (CPU)"
  "$COLMAP" exhaustive_matcher \
    --database_path "$DATABASE" \
    --SiftMatching.use_gpu 0 \
    --SiftMatching.num_threads "$NUM_THREADS" > "$SFM/exhaustive_matcher.log" 2>&1 ||
    { tail -20 "$SFM/exhaustive_matcher.log" >&2; die "exhaustive_matcher failed (log: $SFM/exhaustive_matcher.log)"; }
  echo "   done after $(elapsed) s"

  # The known model must use the database's ids: point_triangulator matches images by id, not by name.
  DB_CAMERA_ID=$(sqlite3 "$DATABASE" "SELECT camera_id FROM cameras;")
  [[ $(wc -l <<< "$DB_CAMERA_ID") == 1 ]] || die "$DATABASE: expected one camera, found: $DB_CAMERA_ID"
  sqlite3 -separator ' ' "$DATABASE" "SELECT image_id, name FROM images;" > "$SFM/database_images.txt"
  echo "$DB_CAMERA_ID PINHOLE $WIDTH $HEIGHT $FX $FY $CX $CY" > "$SFM/known_poses/cameras.txt"
  : > "$SFM/known_poses/points3D.txt"
  # images.txt: two lines an image (the second, the 2D points, may be empty); keep poses, swap in database ids.
  awk -v camera="$DB_CAMERA_ID" '
    NR == FNR { id[$2] = $1; next }
    /^#/ { next }
    expect_points { expect_points = 0; next }
    NF >= 10 {
      name = $10
      if (!(name in id)) { printf "image %s of the known model is not in the database\n", name > "/dev/stderr"; exit 1 }
      print id[name], $2, $3, $4, $5, $6, $7, $8, camera, name
      print ""
      used[name] = 1
      expect_points = 1
    }
    END { for (n in id) if (!(n in used)) { printf "database image %s has no known pose\n", n > "/dev/stderr"; exit 1 } }
  ' "$SFM/database_images.txt" "$SCENE_DIR/sparse/images.txt" > "$SFM/known_poses/images.txt" ||
    die "cannot map the known poses of $SCENE_DIR/sparse/images.txt onto the database ids"
  echo "== known poses: $(wc -l < "$SFM/database_images.txt") images, database camera id $DB_CAMERA_ID"

  echo "== point_triangulator (poses and intrinsics fixed)"
  "$COLMAP" point_triangulator \
    --database_path "$DATABASE" \
    --image_path "$SCENE_DIR/images" \
    --input_path "$SFM/known_poses" \
    --output_path "$SFM/triangulated" \
    --Mapper.ba_refine_focal_length 0 \
    --Mapper.ba_refine_principal_point 0 \
    --Mapper.ba_refine_extra_params 0 \
    --Mapper.num_threads "$NUM_THREADS" > "$SFM/point_triangulator.log" 2>&1 ||
    { tail -20 "$SFM/point_triangulator.log" >&2; die "point_triangulator failed (log: $SFM/point_triangulator.log)"; }
  echo "   done after $(elapsed) s"

  echo "== image_undistorter -> $DENSE_OUT"
  "$COLMAP" image_undistorter \
    --image_path "$SCENE_DIR/images" \
    --input_path "$SFM/triangulated" \
    --output_path "$DENSE_OUT" \
    --output_type COLMAP > "$SFM/image_undistorter.log" 2>&1 ||
    { tail -20 "$SFM/image_undistorter.log" >&2; die "image_undistorter failed (log: $SFM/image_undistorter.log)"; }

  rm -rf "$DENSE_OUT/gt"
  if [[ -d "$SCENE_DIR/gt" ]]; then cp -r "$SCENE_DIR/gt" "$DENSE_OUT/gt"; fi

  "$COLMAP" model_analyzer --path "$DENSE_OUT/sparse" > "$SFM/model_analyzer.log" 2>&1 || true
  POINTS=$(sed -n 's/.*Points: *\([0-9]*\).*/\1/p' "$SFM/model_analyzer.log" | head -1)
  OBSERVATIONS=$(sed -n 's/.*Observations: *\([0-9]*\).*/\1/p' "$SFM/model_analyzer.log" | head -1)
  REPROJECTION=$(sed -n 's/.*Mean reprojection error: *\([0-9.]*\).*/\1/p' "$SFM/model_analyzer.log" | head -1)
  echo "== dense workspace: $DENSE_OUT (images/, sparse/, stereo/, gt/)"
  echo "   points3D: ${POINTS:-?}, observations: ${OBSERVATIONS:-?}, mean reprojection error: ${REPROJECTION:-?} px"
  echo "   total time: $(elapsed) s"
  [[ -n "$POINTS" && "$POINTS" -gt 0 ]] || die "triangulation produced no 3D points (see $SFM/point_triangulator.log)"
}

main "$@"
