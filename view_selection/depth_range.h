// SPDX-License-Identifier: BSD-3-Clause
// Per-view depth bounds for plane sweeping, from the depths of the sparse points a view observes, as
// COLMAP computes them: the 1st and 99th percentile of the positive depths, widened x0.75 / x1.25.
#pragma once

#include "colmap_plugin/formats/workspace.h"

#include <string>
#include <vector>

namespace mvs {

struct DepthRange {
  double min = 0.0;
  double max = 0.0;
  int num_points = 0;  // sparse points with positive depth that bounded it (0 when both bounds were given)
  // The view's sparse points in front of it, and how many of them the range holds: a range given by hand that holds
  // none of them is far from the scene (ComputeDepthRange; DepthRangeFromDepths leaves them 0).
  int num_view_points = 0, num_points_inside = 0;
  double view_points_min = 0, view_points_max = 0;  // their depths' extremes
};

struct DepthRangeOptions {
  // User overrides, -1 = from the sparse model (PatchMatchStereo.depth_min / depth_max).
  double depth_min = -1.0;
  double depth_max = -1.0;
  // A view needs this many sparse points in front of it to bound its depth from the model.
  int min_num_points = 5;
  double min_percentile = 0.01;
  double max_percentile = 0.99;
  double min_stretch = 0.75;
  double max_stretch = 1.25;

  void Check() const;
};

// Percentile rule on raw depths (unsorted is fine; non-positive depths are ignored): index
// floor(n * percentile) of the sorted positive depths, then multiplied by the stretch factor. Throws
// naming `view_name` and the count when fewer than options.min_num_points depths are positive.
DepthRange DepthRangeFromDepths(std::vector<double> depths, const std::string& view_name,
                                const DepthRangeOptions& options = {});

// Depths z = (R X + t).z of the sparse points the view observes (View::point3D_ids).
std::vector<double> SparsePointDepths(const View& view, const SparseModel& model);

// Bounds of one view: overrides first, the sparse model for whatever is left at -1. Throws when the result
// is not 0 < min < max, naming the view.
DepthRange ComputeDepthRange(const View& view, const SparseModel& model, const DepthRangeOptions& options = {});
// Every view of the workspace, in views() order.
std::vector<DepthRange> ComputeDepthRanges(const Workspace& workspace, const DepthRangeOptions& options = {});

}  // namespace mvs
