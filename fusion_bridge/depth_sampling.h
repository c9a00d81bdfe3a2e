// SPDX-License-Identifier: BSD-3-Clause
// Reading a depth map between its pixels without mixing surfaces: bilinear where the four neighbours are valid
// and within 5 % of each other, else the nearest pixel. The geometric filter samples source maps this way, and
// the stereo writes maps at the image's size by sampling the network's half-size map this way.
#pragma once

#include "colmap_plugin/formats/camera.h"
#include "colmap_plugin/formats/mat_file.h"

#include <algorithm>

namespace mvs {

// Lets bilinear interpolation mix only depths of one surface; across a depth edge the nearest pixel is used.
constexpr double kBilinearMaxRelativeSpread = 0.05;

namespace depth_sampling_internal {
// std::floor and std::lround (halves away from zero) for |x| < 2^31, without the library calls that dominated the
// geometric filter's time. x - trunc(x) is exact in doubles, so both give the library's integers exactly.
inline int FloorToInt(double x) {
  const int t = static_cast<int>(x);
  return x < t ? t - 1 : t;
}
inline int RoundHalfAwayFromZero(double x) {
  const int t = static_cast<int>(x);
  const double fraction = x - t;
  return fraction >= 0.5 ? t + 1 : (fraction <= -0.5 ? t - 1 : t);
}
}  // namespace depth_sampling_internal

// Depth at map coordinates (x, y) (pixel centres at integers); <= 0 when there is none. Inline: the geometric filter
// samples every source map once per pixel, candidate and source.
inline double SampleDepth(const MatFile& depth, double x, double y) {
  using depth_sampling_internal::FloorToInt;
  using depth_sampling_internal::RoundHalfAwayFromZero;
  const int w = depth.width();
  const int h = depth.height();
  if (!(x > -0.5 && y > -0.5 && x < w - 0.5 && y < h - 0.5)) return 0.0;
  const int x0 = FloorToInt(x);
  const int y0 = FloorToInt(y);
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
  const int xn = std::clamp(RoundHalfAwayFromZero(x), 0, w - 1);
  const int yn = std::clamp(RoundHalfAwayFromZero(y), 0, h - 1);
  return depth.at(yn, xn);
}

// `depth` resampled to width x height, pixel areas aligned (SourceCoordinate, camera.h), by SampleDepth; invalid
// stays 0.
MatFile UpsampleDepthMap(const MatFile& depth, int width, int height);

// Any map resampled to width x height by its nearest pixel (NearestSourcePixel, camera.h), every channel
// (confidence maps).
MatFile ResizeNearest(const MatFile& map, int width, int height);

}  // namespace mvs
