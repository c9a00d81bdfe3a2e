// SPDX-License-Identifier: BSD-3-Clause
// The pictures evaluate_network writes per view (--Evaluate.dump_path): a depth map in colour and its error
// against the ground truth in grey.
#pragma once

#include <opencv2/core.hpp>

namespace mvs {

// A depth map (CV_32F) coloured over [depth_min, depth_max] at `size` (nearest neighbour); no depth is black.
cv::Mat DepthImage(const cv::Mat& depth, double depth_min, double depth_max, const cv::Size& size);

// |d - d_gt| / d_gt from 1 % (black) to 5 % (white), at the ground truth's size; red where d has no depth.
cv::Mat ErrorImage(const cv::Mat& depth, const cv::Mat& truth);

}  // namespace mvs
