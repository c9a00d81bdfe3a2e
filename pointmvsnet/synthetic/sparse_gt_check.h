// SPDX-License-Identifier: BSD-3-Clause
// Compares a sparse COLMAP model made from a rendered scene (e.g. by scripts/sparse_from_known_poses.sh) with
// the scene's ground-truth depth maps: validates the pixel conventions end to end.
#pragma once

#include "colmap_plugin/formats/sparse_model.h"

#include <string>
#include <vector>

namespace mvs {

struct SparseGroundTruthReport {
  size_t num_points = 0;
  size_t num_compared = 0;                 // track elements whose projection lands on a smooth part of the GT depth
  double median_relative_depth_error = 0;  // |camera z of the point - GT depth at its projection| / GT depth
  double p90_relative_depth_error = 0;
  double median_reprojection_error = 0;  // px, observed keypoint vs projected point
  // Keypoints transferred between the views of a track through the GT depth, with the keypoints taken at
  // image coordinate x + offset, for offsets 0, -0.5, +0.5: the right convention (0) gives the smallest.
  std::vector<double> transfer_offsets{0.0, -0.5, 0.5};
  std::vector<double> median_transfer_errors;
};

// Depth maps are read as `gt_depth_dir`/<image name>.bin. Throws when a map is missing or nothing compares.
SparseGroundTruthReport CompareSparseWithGroundTruth(const SparseModel& model, const std::string& gt_depth_dir);

}  // namespace mvs
