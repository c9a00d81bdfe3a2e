// SPDX-License-Identifier: BSD-3-Clause
// Scores network depth maps (row-major float vectors at any resolution) against cv::Mat ground truth with the
// evaluation library's metrics, so training, validation and the evaluate_network table use one definition.
#pragma once

#include "colmap_plugin/formats/mat_file.h"
#include "evaluation/depth_metrics.h"

#include <opencv2/core.hpp>

#include <vector>

namespace mvs {

MatFile DepthMatToMatFile(const cv::Mat& depth);  // CV_32F, <= 0 = unknown
MatFile DepthVectorToMatFile(int width, int height, const std::vector<float>& depth);

// Pools the pixels of many maps; each map scored within its own depth range (range-relative errors).
class DepthAccuracyMeter {
 public:
  // The "within" fractions are taken at these |d - d_gt| / d_gt thresholds.
  explicit DepthAccuracyMeter(
      const std::vector<double>& relative_thresholds = DepthEvaluationOptions().relative_thresholds);
  void Add(int width, int height, const std::vector<float>& depth, const cv::Mat& ground_truth, double depth_min,
           double depth_max);
  void Add(const cv::Mat& depth, const cv::Mat& ground_truth, double depth_min, double depth_max);
  DepthMetrics Metrics() const { return accumulator_.Metrics(); }
  int num_maps() const { return num_maps_; }

 private:
  DepthErrorAccumulator accumulator_;
  int num_maps_ = 0;
};

}  // namespace mvs
