// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/depth_sampling.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mvs {
namespace {

// Lets bilinear interpolation mix only depths of one surface; across a depth edge the nearest pixel is used.
constexpr double kBilinearMaxRelativeSpread = 0.05;

void CheckSize(const MatFile& map, int width, int height, const char* what) {
  if (map.empty() || width < 1 || height < 1) {
    throw std::invalid_argument(std::string(what) + ": needs a non-empty map and a positive size");
  }
}

}  // namespace

double SampleDepth(const MatFile& depth, double x, double y) {
  const int w = depth.width();
  const int h = depth.height();
  if (!(x > -0.5 && y > -0.5 && x < w - 0.5 && y < h - 0.5)) return 0.0;
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  if (x0 >= 0 && y0 >= 0 && x0 + 1 < w && y0 + 1 < h) {
    const double d00 = depth.at(y0, x0), d01 = depth.at(y0, x0 + 1);
    const double d10 = depth.at(y0 + 1, x0), d11 = depth.at(y0 + 1, x0 + 1);
    const double lo = std::min({d00, d01, d10, d11});
    const double hi = std::max({d00, d01, d10, d11});
    if (lo > 0.0 && hi - lo <= kBilinearMaxRelativeSpread * lo) {
      const double fx = x - x0, fy = y - y0;
      return (1 - fy) * ((1 - fx) * d00 + fx * d01) + fy * ((1 - fx) * d10 + fx * d11);
    }
  }
  const int xn = std::clamp(static_cast<int>(std::lround(x)), 0, w - 1);
  const int yn = std::clamp(static_cast<int>(std::lround(y)), 0, h - 1);
  return depth.at(yn, xn);
}

MatFile UpsampleDepthMap(const MatFile& depth, int width, int height) {
  CheckSize(depth, width, height, "UpsampleDepthMap");
  if (depth.channels() != 1) throw std::invalid_argument("UpsampleDepthMap: needs a 1-channel depth map");
  MatFile out(width, height, 1);
  const double sx = static_cast<double>(depth.width()) / width, sy = static_cast<double>(depth.height()) / height;
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      const double d = SampleDepth(depth, (c + 0.5) * sx - 0.5, (r + 0.5) * sy - 0.5);
      out.at(r, c) = d > 0.0 ? static_cast<float>(d) : 0.0f;
    }
  }
  return out;
}

MatFile ResizeNearest(const MatFile& map, int width, int height) {
  CheckSize(map, width, height, "ResizeNearest");
  MatFile out(width, height, map.channels());
  for (int k = 0; k < map.channels(); ++k) {
    for (int r = 0; r < height; ++r) {
      const int rs = std::min(map.height() - 1, static_cast<int>((r + 0.5) * map.height() / height));
      for (int c = 0; c < width; ++c) {
        const int cs = std::min(map.width() - 1, static_cast<int>((c + 0.5) * map.width() / width));
        out.at(r, c, k) = map.at(rs, cs, k);
      }
    }
  }
  return out;
}

}  // namespace mvs
