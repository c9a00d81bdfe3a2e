#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Sparse points the way users get them, for a scene with known cameras: `colmap_pointmvsnet_research
# triangulate_known_poses` (COLMAP SIFT on CPU with the known PINHOLE intrinsics, exhaustive matching,
# point_triangulator on the fixed poses, image_undistorter into DENSE_OUT, the scene's gt/ copied beside it;
# pointmvsnet/research/known_pose_sfm.h).
#
# Usage: scripts/sparse_from_known_poses.sh SCENE_DIR DENSE_OUT
# Environment: COLMAP (default: colmap), NUM_THREADS (default: -1 = all cores), SIFT_MAX_NUM_FEATURES (default 8192,
# COLMAP's; fewer makes exhaustive matching much faster), MVS_RESEARCH_BIN (default: the source tree's build/ or the
# installed prefix's colmap_pointmvsnet_research).
set -euo pipefail
if [[ $# -ne 2 ]]; then
  echo "Usage: $0 SCENE_DIR DENSE_OUT" >&2
  exit 2
fi
HERE=$(cd "$(dirname "$0")" && pwd)
if [[ -z ${MVS_RESEARCH_BIN:-} ]]; then
  if [[ -d $HERE/../colmap_plugin ]]; then
    MVS_RESEARCH_BIN=$HERE/../build/pointmvsnet/research/commands/colmap_pointmvsnet_research  # source tree
  else
    MVS_RESEARCH_BIN=$HERE/../../../bin/colmap_pointmvsnet_research  # <prefix>/share/colmap_pointmvsnet/scripts
  fi
fi
if [[ ! -x $MVS_RESEARCH_BIN ]]; then
  echo "ERROR: $MVS_RESEARCH_BIN: not built (run scripts/build.sh, or set MVS_RESEARCH_BIN)" >&2
  exit 1
fi
exec "$MVS_RESEARCH_BIN" triangulate_known_poses --scene_path "$1" --output_path "$2" --colmap_path "${COLMAP:-colmap}" \
  --num_threads "${NUM_THREADS:--1}" --SiftExtraction.max_num_features "${SIFT_MAX_NUM_FEATURES:-8192}"
