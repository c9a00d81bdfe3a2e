// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/depth_accuracy.h"

#include <cmath>
#include <stdexcept>

namespace mvs {

MatFile DepthMatToMatFile(const cv::Mat& depth) {
  if (depth.type() != CV_32F) throw std::invalid_argument("DepthMatToMatFile: depth must be CV_32F");
  MatFile mat(depth.cols, depth.rows, 1);
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) {
      const float value = depth.at<float>(r, c);
      mat.at(r, c) = std::isfinite(value) ? value : 0.0f;
    }
  return mat;
}

MatFile DepthVectorToMatFile(int width, int height, const std::vector<float>& depth) {
  if (width <= 0 || height <= 0 || depth.size() != static_cast<size_t>(width) * height)
    throw std::invalid_argument("DepthVectorToMatFile: size does not match width x height");
  MatFile mat(width, height, 1);
  for (size_t i = 0; i < depth.size(); ++i) mat.data()[i] = std::isfinite(depth[i]) ? depth[i] : 0.0f;
  return mat;
}

namespace {

DepthEvaluationOptions WithRelativeThresholds(const std::vector<double>& thresholds) {
  DepthEvaluationOptions options;
  options.relative_thresholds = thresholds;
  options.Check();
  return options;
}

}  // namespace

DepthAccuracyMeter::DepthAccuracyMeter(const std::vector<double>& relative_thresholds)
    : accumulator_(WithRelativeThresholds(relative_thresholds)) {}

void DepthAccuracyMeter::Add(int width, int height, const std::vector<float>& depth, const cv::Mat& ground_truth,
                             double depth_min, double depth_max) {
  accumulator_.Add(DepthVectorToMatFile(width, height, depth), DepthMatToMatFile(ground_truth), "depth map", depth_min,
                   depth_max);
  ++num_maps_;
}

void DepthAccuracyMeter::Add(const cv::Mat& depth, const cv::Mat& ground_truth, double depth_min, double depth_max) {
  accumulator_.Add(DepthMatToMatFile(depth), DepthMatToMatFile(ground_truth), "depth map", depth_min, depth_max);
  ++num_maps_;
}

}  // namespace mvs
