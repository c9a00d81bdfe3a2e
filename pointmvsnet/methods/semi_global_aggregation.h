// SPDX-License-Identifier: BSD-3-Clause
// Semi-global aggregation of a plane-sweep cost volume (Hirschmueller, "Stereo processing by semiglobal matching
// and mutual information", PAMI 2008): each pixel's cost of each plane is summed with the best costs of the
// pixels before it along 8 (or 4) straight image paths, plus a small penalty where the neighbour's plane differs
// by one and a large one where it jumps further. Winner-take-all over the sums then gives depths that follow
// smooth surfaces where a window's NCC alone is ambiguous (weak texture), and keeps depth edges where the image
// has an edge (the large penalty shrinks with the grey-level step along the path).
//
// OpenCV's StereoSGBM does this only for rectified pairs and with its own matching cost, so it cannot take a
// multi-view NCC volume; hence this file.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace mvs {

struct SemiGlobalOptions {
  int num_paths = 8;  // 4: the rows and columns both ways; 8: also the diagonals
  // The penalties are in cost units ((1 - NCC) / 2), the real validation's best pair (docs/quality.md,
  // "Semi-global aggregation").
  double small_penalty = 0.04;  // P1: the neighbour's plane is one plane off
  double large_penalty = 0.3;   // P2: the neighbour's plane is further off, where the image is flat along the path
  // The large penalty is divided by 1 + |grey step| / edge_gray_levels (8-bit units) along the path, never
  // below the small one: depth may jump where the image has an edge.
  double edge_gray_levels = 8.0;

  void Check() const;  // throws std::invalid_argument
};

// `costs`: one CV_32F map per plane, all of one size, in plane order (neighbouring planes are neighbouring
// depths); lower is better. `guide`: the reference image as CV_32F grey, the same size. Returns the aggregated
// costs divided by the number of paths, in the same layout (so that they stay in the costs' units).
std::vector<cv::Mat> AggregateSemiGlobally(const std::vector<cv::Mat>& costs, const cv::Mat& guide,
                                           const SemiGlobalOptions& options);

}  // namespace mvs
