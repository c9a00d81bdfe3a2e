// SPDX-License-Identifier: BSD-3-Clause
// Reading a depth map between its pixels without mixing surfaces: bilinear where the four neighbours are valid
// and within 5 % of each other, else the nearest pixel. The geometric filter samples source maps this way, and
// the stereo writes maps at the image's size by sampling the network's half-size map this way.
#pragma once

#include "colmap_plugin/formats/mat_file.h"

namespace mvs {

// Depth at map coordinates (x, y) (pixel centres at integers); <= 0 when there is none.
double SampleDepth(const MatFile& depth, double x, double y);

// `depth` resampled to width x height (same field of view: pixel centres scaled), by SampleDepth; invalid stays 0.
MatFile UpsampleDepthMap(const MatFile& depth, int width, int height);

// Any map resampled to width x height by its nearest pixel, every channel (confidence maps).
MatFile ResizeNearest(const MatFile& map, int width, int height);

}  // namespace mvs
