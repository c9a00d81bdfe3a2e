// SPDX-License-Identifier: BSD-3-Clause
// The classical method: plane-sweep NCC stereo (plane_sweep_stereo.h) on the views the network would get,
// scaled as the network scales them, returned as a DepthEstimate; registered as "plane_sweep" (depth_method.h).
// `patch_match_stereo --PatchMatchStereo.method plane_sweep` runs it (a CPU method without weights, and the
// reference beside every quality figure); `evaluate_network` scores it beside the network.
#pragma once

#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/methods/plane_sweep_stereo.h"

#include <string>
#include <vector>

namespace mvs {

// The plane sweep's options group (depth_method.h), declared on the command line in plane_sweep_method.cc
// (--PlaneSweep.*): the plane_sweep method's, and those the network's sweep candidates start from.
struct PlaneSweepMethodOptions {
  PlaneSweepOptions sweep;  // its num_planes is the count the pipeline resolves from num_planes
  // --PlaneSweep.num_planes: planes of the plane_sweep method's sweeps (and of the network's candidates where
  // StereoOptions::sweep_candidate_num_planes is -1); -1: the network's num_depth_planes.
  int num_planes = -1;
  // --PlaneSweep.extra_window_shares: with the plane_sweep method, further sweeps in the same pass with windows of
  // these shares of the image's longest side, written as <name>.sweep_1.bin, sweep_2, ...: the geometric filter's
  // further candidates (the fast preset). Empty: one sweep. The text as given is parsed into the numbers after parsing.
  std::vector<double> extra_window_shares;
  std::string extra_window_shares_text = "none";
  int max_image_size = -1;  // the maps' longest side (NetworkImageSize's), -1: the image's; the pipeline's
  WorkingResolution working = kDefaultWorkingResolution;  // --PlaneSweep.working_*

  // Throws std::invalid_argument naming the --PlaneSweep option that is wrong.
  void Check() const;
};

// `view` resized to `size` (cv::resize's area averaging), its camera scaled to that size (camera.h).
InputView ViewAtSize(const InputView& view, const cv::Size& size);
// The sources of a reference scaled to `reference_size`: each keeps its own aspect, scaled by the reference's
// factor (at least 8 pixels a side).
std::vector<InputView> SourcesAtReferenceScale(const InputView& reference, const std::vector<InputView>& sources,
                                               const cv::Size& reference_size);

// "plane-sweep NCC stereo (96 planes, windows of 3 % of the image's side)": the method's and each sweep candidate's.
std::string PlaneSweepDescription(const PlaneSweepOptions& options);

// Depth of `reference` at NetworkImageSize (depth_estimator.h); both confidence channels carry the sweep's confidence,
// so a photometric filter on (coarse, flow) confidence applies the stricter of its two thresholds.
DepthEstimate EstimateByPlaneSweep(const InputView& reference, const std::vector<InputView>& sources, double depth_min,
                                   double depth_max, const PlaneSweepOptions& options, int max_image_size);
// The same with several windows in one pass (PlaneSweepStereoWindows), one estimate per radius; the pass's time is
// one stage of the first estimate ("plane_sweep", or "plane_sweep xN" for N windows).
std::vector<DepthEstimate> EstimateByPlaneSweepWindows(const InputView& reference,
                                                       const std::vector<InputView>& sources, double depth_min,
                                                       double depth_max, const PlaneSweepOptions& options,
                                                       const std::vector<int>& window_radii, int max_image_size);

}  // namespace mvs
