// SPDX-License-Identifier: BSD-3-Clause
// Scores of depth maps against ground-truth depth maps: completeness, absolute / relative / depth-range-relative
// errors (mean, median) and the fractions of pixels within relative thresholds.
#pragma once

#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/workspace.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace mvs {

// The truth pixel that map pixel `index` (of `map_size` along one axis) is scored against, when the truth has
// `truth_size` pixels along it: index * truth_size / map_size, rounded, within the truth.
inline int TruthIndex(int index, int map_size, int truth_size) {
  return std::min(truth_size - 1, static_cast<int>(std::lround(static_cast<double>(index) * truth_size / map_size)));
}

struct DepthEvaluationOptions {
  std::vector<double> relative_thresholds = {0.005, 0.01, 0.02};  // |d - d_gt| / d_gt
  std::vector<double> range_thresholds = {0.005, 0.01, 0.02};     // |d - d_gt| / (depth_max - depth_min)
  // The view's depth range for range-relative errors; <= 0: the range of the valid ground truth.
  double depth_min = -1.0;
  double depth_max = -1.0;

  void Check() const;
};

struct DepthMetrics {
  size_t num_gt_valid = 0;              // pixels with ground truth (> 0)
  size_t num_predicted = 0;             // of those, pixels with a prediction (> 0)
  size_t num_predicted_without_gt = 0;  // predictions where there is no ground truth (not scored)
  double completeness = 0.0;            // num_predicted / num_gt_valid
  double mean_abs_error = 0.0;          // over the predicted pixels, in scene units
  double median_abs_error = 0.0;
  double mean_relative_error = 0.0;  // |d - d_gt| / d_gt
  double median_relative_error = 0.0;
  double mean_range_error = 0.0;  // |d - d_gt| / (depth_max - depth_min)
  double median_range_error = 0.0;
  std::vector<double> relative_thresholds;
  std::vector<double> accurate_fraction_relative;  // of the predicted pixels, those within each threshold
  std::vector<double> recall_relative;             // of the ground-truth pixels, predicted and within it
  std::vector<double> range_thresholds;
  std::vector<double> accurate_fraction_range;
  std::vector<double> recall_range;
};

// Collects per-pixel errors of one or many maps, so whole-workspace figures pool every pixel.
class DepthErrorAccumulator {
 public:
  explicit DepthErrorAccumulator(const DepthEvaluationOptions& options = {});
  // The prediction may have another resolution than the ground truth: each predicted pixel (c, r) of a w x h
  // map is compared with the ground-truth pixel at the same image point (round(c * W / w), round(r * H / h)).
  // depth_min / depth_max > 0 give this map's depth range (else the options', else the ground truth's).
  void Add(const MatFile& predicted, const MatFile& ground_truth, const std::string& name = "depth map",
           double depth_min = -1.0, double depth_max = -1.0);
  // Counts a view with ground truth but no prediction (completeness 0 for its pixels).
  void AddMissing(const MatFile& ground_truth);
  DepthMetrics Metrics() const;

 private:
  DepthEvaluationOptions options_;
  size_t num_gt_valid_ = 0;
  size_t num_predicted_without_gt_ = 0;
  std::vector<float> abs_errors_;
  std::vector<float> relative_errors_;
  std::vector<float> range_errors_;
};

DepthMetrics EvaluateDepthMap(const MatFile& predicted, const MatFile& ground_truth,
                              const DepthEvaluationOptions& options = {});

struct WorkspaceDepthEvaluation {
  std::vector<std::pair<std::string, DepthMetrics>> views;  // views with ground truth, in view order
  DepthMetrics overall;                                     // every pixel of those views pooled
  std::vector<std::string> without_prediction;              // ground truth but no predicted map (scored as empty)
  std::vector<std::string> without_ground_truth;            // skipped
};

// Scores stereo/depth_maps/<name>.<input_type>.bin against <gt_path>/depth_maps/<name>.bin for every view.
// Each view's depth range for the range-relative errors is its sparse range (ComputeDepthRange; options'
// depth_min / depth_max override it, and the ground truth's range is used when the view sees too few points).
WorkspaceDepthEvaluation EvaluateWorkspaceDepthMaps(const Workspace& workspace, const std::string& gt_path,
                                                    const std::string& input_type,
                                                    const DepthEvaluationOptions& options = {});

// "<gt_path>/depth_maps/<name>.bin"
std::string GroundTruthDepthMapPath(const std::string& gt_path, const std::string& name);

}  // namespace mvs
