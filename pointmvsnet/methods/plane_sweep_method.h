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

// The plane_sweep method's options group (depth_method.h): the sweep, and the size it works at (the maps' limit and
// the working resolution below it).
struct PlaneSweepMethodOptions {
  PlaneSweepOptions sweep;
  int max_image_size = -1;  // the maps' longest side (NetworkImageSize's), -1: the image's
  WorkingResolution working;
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
