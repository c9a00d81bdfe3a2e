// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/depth_sampling.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mvs {
namespace {

void CheckSize(const MatFile& map, int width, int height, const char* what) {
  if (map.empty() || width < 1 || height < 1) {
    throw std::invalid_argument(std::string(what) + ": needs a non-empty map and a positive size");
  }
}

}  // namespace

MatFile UpsampleDepthMap(const MatFile& depth, int width, int height) {
  CheckSize(depth, width, height, "UpsampleDepthMap");
  if (depth.channels() != 1) throw std::invalid_argument("UpsampleDepthMap: needs a 1-channel depth map");
  MatFile out(width, height, 1);
  const double sx = static_cast<double>(depth.width()) / width, sy = static_cast<double>(depth.height()) / height;
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      const double d = SampleDepth(depth, SourceCoordinate(c, sx), SourceCoordinate(r, sy));
      out.at(r, c) = d > 0.0 ? static_cast<float>(d) : 0.0f;
    }
  }
  return out;
}

MatFile ResizeNearest(const MatFile& map, int width, int height) {
  CheckSize(map, width, height, "ResizeNearest");
  MatFile out(width, height, map.channels());
  const size_t plane = static_cast<size_t>(map.width()) * map.height(), out_plane = static_cast<size_t>(width) * height;
  for (int k = 0; k < map.channels(); ++k) {
    ResampleNearest(map.data().data() + k * plane, map.width(), map.height(), out.data().data() + k * out_plane, width,
                    height);
  }
  return out;
}

}  // namespace mvs
