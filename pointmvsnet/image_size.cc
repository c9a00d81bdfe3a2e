// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/image_size.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mvs {

cv::Size NetworkImageSize(int width, int height, int max_image_size) {
  double factor = 1.0;
  if (max_image_size > 0 && std::max(width, height) > max_image_size)
    factor = static_cast<double>(max_image_size) / std::max(width, height);
  auto round8 = [](double v) { return std::max(8, static_cast<int>(std::lround(v / 8.0)) * 8); };
  return cv::Size(round8(width * factor), round8(height * factor));
}

int WorkingResolution::LongestSideFor(int map_side) const {
  long side = std::lround(scale * map_side);
  side = std::max<long>(side, std::min(map_side, min_image_size));
  if (max_image_size > 0) side = std::min<long>(side, max_image_size);
  return side < map_side ? static_cast<int>(side) : -1;
}

int WorkingResolution::StageMaxImageSize(int width, int height, int maps_max_image_size) const {
  const cv::Size maps = NetworkImageSize(width, height, maps_max_image_size);
  const int working = LongestSideFor(std::max(maps.width, maps.height));
  return working > 0 ? working : maps_max_image_size;
}

void WorkingResolution::Check(const std::string& prefix) const {
  if (!(scale > 0 && scale <= 1))
    throw std::invalid_argument(prefix + "working_scale must be in (0, 1], got " + std::to_string(scale));
  if (min_image_size < 64)
    throw std::invalid_argument(prefix + "working_min_image_size must be >= 64, got " + std::to_string(min_image_size));
  if (max_image_size > 0 && max_image_size < min_image_size) {
    throw std::invalid_argument(prefix + "working_max_image_size must be -1 or >= working_min_image_size (" +
                                std::to_string(min_image_size) + "), got " + std::to_string(max_image_size));
  }
}

int CoarseDownscale(const cv::Size& size, int coarse_max_image_size) {
  int factor = 1;
  if (coarse_max_image_size > 0)
    while (std::max(size.width, size.height) > factor * coarse_max_image_size) factor *= 2;
  return factor;
}

}  // namespace mvs
