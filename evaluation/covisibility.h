// SPDX-License-Identifier: BSD-3-Clause
// Which pixels of a reference ground-truth depth map some source view sees: in the source's image, in front of
// it, and not occluded there (the source's own ground-truth depth agrees). Stereo can only measure those; the
// rest (occluded in every source, or outside them) a network can at best guess from context.
#pragma once

#include "colmap_plugin/formats/camera.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <vector>

namespace mvs {

// A camera at its depth map's size with its ground-truth depth map (CV_32F, <= 0 where unknown).
struct DepthView : PinholeCamera {
  cv::Mat depth;
};

// CV_8U mask at the reference depth map's size: 1 where the reference has ground truth and at least one source
// sees that surface point, i.e. one of the four source pixels around its projection has a depth within
// `relative_tolerance` of the point's depth in the source. Throws std::invalid_argument on empty or non-CV_32F maps.
cv::Mat SeenBySources(const DepthView& reference, const std::vector<DepthView>& sources, double relative_tolerance);

// `depth` with every pixel outside `mask` set to 0 (unknown).
cv::Mat MaskedDepth(const cv::Mat& depth, const cv::Mat& mask);

}  // namespace mvs
