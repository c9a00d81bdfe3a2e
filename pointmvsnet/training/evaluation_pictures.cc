// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/evaluation_pictures.h"

#include "pointmvsnet/input_view.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace mvs {

cv::Mat DepthImage(const cv::Mat& depth, double depth_min, double depth_max, const cv::Size& size) {
  cv::Mat scaled, coloured, resized;
  depth.convertTo(scaled, CV_8U, 255.0 / (depth_max - depth_min), -255.0 * depth_min / (depth_max - depth_min));
  cv::applyColorMap(scaled, coloured, cv::COLORMAP_TURBO);
  coloured.setTo(cv::Scalar::all(0), depth <= 0);
  cv::resize(coloured, resized, size, 0, 0, cv::INTER_NEAREST);
  return resized;
}

cv::Mat ErrorImage(const cv::Mat& depth, const cv::Mat& truth) {
  const cv::Mat sampled = ResizeNearestMap(depth, truth.size());
  cv::Mat image(truth.size(), CV_8UC3, cv::Scalar::all(0));
  for (int r = 0; r < truth.rows; ++r)
    for (int c = 0; c < truth.cols; ++c) {
      const float t = truth.at<float>(r, c), d = sampled.at<float>(r, c);
      if (!(t > 0)) continue;
      if (!(d > 0)) {
        image.at<cv::Vec3b>(r, c) = cv::Vec3b(0, 0, 255);
        continue;
      }
      const double error = std::abs(d - t) / t;
      const double shade = std::clamp((error - 0.01) / 0.04, 0.0, 1.0);
      image.at<cv::Vec3b>(r, c) = cv::Vec3b::all(static_cast<uint8_t>(shade * 255));
    }
  return image;
}

}  // namespace mvs
