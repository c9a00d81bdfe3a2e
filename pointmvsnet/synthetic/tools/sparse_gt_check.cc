// SPDX-License-Identifier: BSD-3-Clause
// Developer tool (not installed): compares the sparse points of a COLMAP workspace made from a rendered
// scene (e.g. by scripts/sparse_from_known_poses.sh) with the ground-truth depth maps.
// Usage: synthetic_sparse_gt_check WORKSPACE GT_DEPTH_DIR
#include "pointmvsnet/synthetic/sparse_gt_check.h"

#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s WORKSPACE GT_DEPTH_DIR\n", argv[0]);
    return 1;
  }
  try {
    const mvs::SparseModel model = mvs::ReadSparseModel(std::string(argv[1]) + "/sparse");
    const mvs::SparseGroundTruthReport report = mvs::CompareSparseWithGroundTruth(model, argv[2]);
    std::printf("points3D %zu, compared track elements %zu\n", report.num_points, report.num_compared);
    std::printf("relative depth error (point z vs GT depth at its projection): median %.4f%%, 90%% %.4f%%\n",
                100 * report.median_relative_depth_error, 100 * report.p90_relative_depth_error);
    std::printf("reprojection error: median %.4f px\n", report.median_reprojection_error);
    for (size_t i = 0; i < report.transfer_offsets.size(); ++i) {
      std::printf("GT keypoint transfer error with keypoints at x%+.1f: median %.4f px\n", report.transfer_offsets[i],
                  report.median_transfer_errors[i]);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 1;
  }
  return 0;
}
