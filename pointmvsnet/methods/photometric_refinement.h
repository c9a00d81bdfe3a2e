// SPDX-License-Identifier: BSD-3-Clause
// Photometric refinement of a depth map: a local NCC search around each pixel's depth, as PatchMatch-style
// methods refine an initial guess. The network is robust where the image is ambiguous but its depth is coarse
// on real photographs (docs/quality.md); NCC over the source views is precise where the image is textured.
// So each pixel tests depths d * (1 + k * step) for k in [-n, n] around the network's d, keeps the best by the
// mean NCC over the sources, narrows the step and repeats; pixels without texture or without a clear NCC peak
// inside the searched range keep the network's depth.
//
// The NCC windows follow the map's surface: at hypothesis k every window pixel q is projected at its own depth
// d(q) * (1 + k * step), so a slanted surface stays slanted (a fronto-parallel window would not fit it), and
// one hypothesis is one remap of each source for the whole image.
#pragma once

#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/methods/plane_sweep_stereo.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace mvs {

struct PhotometricRefinementOptions {
  // Search rounds (0: no refinement). The defaults below were chosen on the real validation with registered
  // poses (docs/quality.md gives the figures).
  int rounds = 2;
  double search_range = 0.4;  // first round: relative offsets in [-search_range, search_range]
  int steps_per_side = 12;    // first round: hypotheses on each side of the current depth
  // Later rounds search one step of the round before on each side, in this many steps.
  int refine_steps_per_side = 4;
  int window_radius = 3;  // (2 r + 1)^2 NCC windows
  double min_ncc = 0.2;   // best mean NCC below this keeps the input depth
  // The best NCC must exceed the mean over the searched hypotheses by this much: a window whose NCC stays high
  // along the whole search (an edge or a smooth gradient matches itself when shifted along it) has no peak.
  double min_peak_margin = 0.05;
  // First round: a move of more than gain_free_range (relative) must raise the NCC over the NCC at the search's
  // centre by min_gain (the input depth; with first_shape_sigma, the input blurred, where the search is centred). Where
  // the input is right its own NCC is high and a chance peak far from it rarely beats it by much; where it is wrong its
  // NCC is low. Small moves, where the NCC curve is still rising, are free.
  double min_gain = 0.0;
  double gain_free_range = 0.05;
  // 8-bit grey levels: flatter reference windows keep the input depth. The sweep's 1 raises the real validation's
  // fused F but loses per-pixel accuracy on the synthetic test scenes (docs/quality.md).
  double min_texture_sigma = 2.0;
  // NCC averaged over the best this many sources that see the window (0: all), so a source that does not see
  // the point (occlusion) does not pull the mean down.
  int num_best_sources = 0;
  // Later rounds: the windows follow this median of the round before's map (3 or 5; 0: that map itself), and
  // each pixel searches twice the range around the median's depth. The first round's moves are per pixel, so
  // the map they leave is jagged, and a window following it samples the sources off the surface.
  int shape_median_size = 5;
  // First round: the windows follow the input blurred with a Gaussian of this sigma (map pixels; 0: the input
  // itself), and each pixel searches around the blurred depth.
  double first_shape_sigma = 12;
  // Pixels no round found an NCC peak for: 0 keep the input depth; 1 drop it (depth 0) where the reference window
  // has texture (min_texture_sigma), since a textured window without a peak near the input is likely a wrong
  // input; 2 drop it also on flat windows.
  int drop_unconfirmed = 1;

  bool Enabled() const { return rounds > 0; }
  // These options with fields replaced by "name=value,name=value" (the field names above); throws
  // std::invalid_argument naming an unknown field or a bad value.
  PhotometricRefinementOptions WithOverrides(const std::string& overrides) const;
  // Throws std::invalid_argument naming the field as `prefix` + name (commands pass "--Section.").
  void Check(const std::string& prefix = "PhotometricRefinementOptions::") const;
};

struct PhotometricRefinementResult {
  cv::Mat depth;                // CV_32F, the input's size; 0 where the input was 0
  cv::Mat best_ncc;             // CV_32F, mean NCC at the last round's winner (-1 where no source saw the window)
  double changed_fraction = 0;  // of the pixels with a depth, those the search moved
  double dropped_fraction = 0;  // of the pixels with a depth, those drop_unconfirmed set to 0
};

// `depth` (CV_32F, 0 = none) is the reference's depth at the reference image's size; sources keep their own
// sizes (K for each). Throws std::invalid_argument when there is no source or the sizes disagree.
PhotometricRefinementResult RefineDepthPhotometrically(const InputView& reference,
                                                       const std::vector<InputView>& sources, const cv::Mat& depth,
                                                       const PhotometricRefinementOptions& options);

// The same for views as the stereo methods take them: they are scaled to the map's size first (pixel c of a
// w-wide map is image coordinate c * W / w; sources by the reference's factor).
PhotometricRefinementResult RefineDepthMapPhotometrically(const InputView& reference,
                                                          const std::vector<InputView>& sources, const cv::Mat& depth,
                                                          const PhotometricRefinementOptions& options);

}  // namespace mvs
