// SPDX-License-Identifier: BSD-3-Clause
// A view as the depth methods take it: an image and its camera (colmap_plugin/formats/camera.h) at the image's
// size.
#pragma once

#include "colmap_plugin/formats/camera.h"

#include <opencv2/core.hpp>

#include <stdexcept>

namespace mvs {

// The image as cv::imread gives it (8-bit BGR or gray; float images are taken as they are). The camera's width and
// height are the image's.
struct InputView : PinholeCamera {
  cv::Mat image;
};

// A one-channel float map of a view (a depth label, a ground truth) at another size, by the one nearest-neighbour
// resampler of maps (ResampleNearest, camera.h). Throws std::invalid_argument for another type.
inline cv::Mat ResizeNearestMap(const cv::Mat& map, const cv::Size& size) {
  if (map.type() != CV_32FC1 || size.width < 1 || size.height < 1)
    throw std::invalid_argument("ResizeNearestMap: needs a one-channel float map and a positive size");
  const cv::Mat source = map.isContinuous() ? map : map.clone();
  cv::Mat out(size, CV_32FC1);
  ResampleNearest(source.ptr<float>(), source.cols, source.rows, out.ptr<float>(), size.width, size.height);
  return out;
}

}  // namespace mvs
