// SPDX-License-Identifier: BSD-3-Clause
// The sizes a view is processed at, shared by the network and the classical stages: the network's grid (sides in
// multiples of 8), the coarse stage's decimation, and a stage's working resolution below the maps' size.
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace mvs {

// Size the network sees for a W x H image: scaled down to max_image_size (if > 0), sides rounded to the
// nearest multiple of 8 (the maps' grid; the plane-sweep baseline uses it too).
cv::Size NetworkImageSize(int width, int height, int max_image_size);

// The power of 2 by which the coarse stage decimates an image of the network size `size` so that its longest
// side is at most coarse_max_image_size (<= 0: 1, no decimation).
int CoarseDownscale(const cv::Size& size, int coarse_max_image_size);

// The resolution a stage works at below the maps' (as OpenMVS's resolution level): `scale` of the maps' longest
// side, never below min_image_size (nor above the maps' side), and at most max_image_size (<= 0: no limit).
// The stage's maps are then upsampled to the maps' size by the caller.
struct WorkingResolution {
  double scale = 1.0;
  int max_image_size = -1;
  int min_image_size = 320;
  // The longest-side limit (NetworkImageSize's max_image_size) of a stage whose maps have the longest side
  // `map_side`: -1 where it works at the maps' size.
  int LongestSideFor(int map_side) const;
  // The max_image_size a stage passes to NetworkImageSize for a W x H image whose maps are limited to
  // `maps_max_image_size`: the working limit where it is smaller than the maps', else maps_max_image_size.
  int StageMaxImageSize(int width, int height, int maps_max_image_size) const;
  // Whether the rule works below some maps' size (a share below 1 or a cap); a rule that never does leaves the
  // records it would change (the adapted statistics' schedule) as they were before the rule existed.
  bool MayReduce() const { return scale < 1 || max_image_size > 0; }
  // Throws std::invalid_argument naming the fields as `prefix` + "working_scale", "working_max_image_size", ...
  void Check(const std::string& prefix) const;
};

// The network's and the sweeps' default: half the maps' longest side, at least 320 and at most 1280 pixels.
inline constexpr WorkingResolution kDefaultWorkingResolution{0.5, 1280, 320};

}  // namespace mvs
