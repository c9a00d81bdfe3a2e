// SPDX-License-Identifier: BSD-3-Clause
#include "view_selection/depth_range.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace mvs {

void DepthRangeOptions::Check() const {
  const auto check_override = [](double value, const char* name) {
    if (!(value == -1.0 || value > 0.0) || !std::isfinite(value)) {
      std::ostringstream message;
      message << "depth range: " << name << " must be -1 (from the sparse model) or > 0, got " << value;
      throw std::runtime_error(message.str());
    }
  };
  check_override(depth_min, "depth_min");
  check_override(depth_max, "depth_max");
  if (depth_min > 0.0 && depth_max > 0.0 && depth_min >= depth_max) {
    std::ostringstream message;
    message << "depth range: depth_min (" << depth_min << ") must be < depth_max (" << depth_max << ")";
    throw std::runtime_error(message.str());
  }
  if (min_num_points < 1) throw std::runtime_error("depth range: min_num_points must be >= 1");
  if (!(min_percentile >= 0.0 && min_percentile <= max_percentile && max_percentile < 1.0)) {
    throw std::runtime_error("depth range: percentiles must satisfy 0 <= min_percentile <= max_percentile < 1");
  }
  if (!(min_stretch > 0.0 && min_stretch <= 1.0 && max_stretch >= 1.0)) {
    throw std::runtime_error("depth range: stretch factors must satisfy 0 < min_stretch <= 1 <= max_stretch");
  }
}

DepthRange DepthRangeFromDepths(std::vector<double> depths, const std::string& view_name,
                                const DepthRangeOptions& options) {
  depths.erase(std::remove_if(depths.begin(), depths.end(), [](double d) { return !(d > 0.0) || !std::isfinite(d); }),
               depths.end());
  const int count = static_cast<int>(depths.size());
  if (count < options.min_num_points) {
    std::ostringstream message;
    message << "image " << view_name << " sees only " << count << " sparse point(s) in front of its camera; at least "
            << options.min_num_points
            << " are needed to bound its depth range. Give the range explicitly "
               "(--PatchMatchStereo.depth_min / depth_max) or improve the sparse model.";
    throw std::runtime_error(message.str());
  }
  std::sort(depths.begin(), depths.end());
  const auto at_percentile = [&](double percentile) {
    const size_t index = std::min(depths.size() - 1, static_cast<size_t>(depths.size() * percentile));
    return depths[index];
  };
  DepthRange range;
  range.min = at_percentile(options.min_percentile) * options.min_stretch;
  range.max = at_percentile(options.max_percentile) * options.max_stretch;
  range.num_points = count;
  return range;
}

std::vector<double> SparsePointDepths(const View& view, const SparseModel& model) {
  std::vector<double> depths;
  depths.reserve(view.point3D_ids.size());
  for (const uint64_t id : view.point3D_ids) {
    const auto it = model.points3D.find(id);
    if (it == model.points3D.end()) {
      throw std::runtime_error("depth range: view " + view.name + " observes point3D " + std::to_string(id) +
                               ", which the sparse model lacks");
    }
    depths.push_back(view.R.row(2).dot(it->second.xyz) + view.t.z());
  }
  return depths;
}

DepthRange ComputeDepthRange(const View& view, const SparseModel& model, const DepthRangeOptions& options) {
  options.Check();
  DepthRange range;
  if (options.depth_min <= 0.0 || options.depth_max <= 0.0) {
    range = DepthRangeFromDepths(SparsePointDepths(view, model), view.name, options);
  }
  if (options.depth_min > 0.0) range.min = options.depth_min;
  if (options.depth_max > 0.0) range.max = options.depth_max;
  // Only when a bound was given: the model's points then need not lie in the range (a view may lack them).
  if (options.depth_min > 0.0 || options.depth_max > 0.0) {
    for (const double depth : SparsePointDepths(view, model)) {
      if (!(depth > 0.0) || !std::isfinite(depth)) continue;
      range.view_points_min = range.num_view_points == 0 ? depth : std::min(range.view_points_min, depth);
      range.view_points_max = range.num_view_points == 0 ? depth : std::max(range.view_points_max, depth);
      ++range.num_view_points;
      range.num_points_inside += depth >= range.min && depth <= range.max;
    }
  }
  if (!(range.min > 0.0 && range.min < range.max)) {
    std::ostringstream message;
    message << "image " << view.name << ": depth range [" << range.min << ", " << range.max
            << "] is empty; check depth_min / depth_max against the scene (sparse range is "
            << (range.num_points > 0 ? "used for the other bound" : "unused") << ")";
    throw std::runtime_error(message.str());
  }
  return range;
}

std::vector<DepthRange> ComputeDepthRanges(const Workspace& workspace, const DepthRangeOptions& options) {
  std::vector<DepthRange> ranges;
  ranges.reserve(workspace.views().size());
  for (const View& view : workspace.views()) ranges.push_back(ComputeDepthRange(view, workspace.model(), options));
  return ranges;
}

}  // namespace mvs
