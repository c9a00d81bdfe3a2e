// SPDX-License-Identifier: BSD-3-Clause
#include "view_selection/stereo_view_plan.h"

#include <filesystem>
#include <stdexcept>

namespace mvs {

StereoViewPlan PlanStereoView(const Workspace& workspace, const PatchMatchEntry& entry,
                              const StereoViewPlanOptions& options) {
  namespace fs = std::filesystem;
  StereoViewPlan plan;
  plan.view_index = workspace.ViewIndex(entry.reference);
  const View& view = workspace.view(plan.view_index);
  try {
    if (!fs::is_regular_file(view.image_path)) {
      plan.missing_images.push_back(view.image_path);
      plan.allowed_missing = options.allow_missing_files;
      throw std::runtime_error(view.image_path + ": its image is missing");
    }
    for (const ScoredView& source : SelectSourceViews(workspace, entry).sources) {
      if (static_cast<int>(plan.sources.size()) >= options.max_sources) break;
      const std::string& path = workspace.view(source.view_index).image_path;
      if (!fs::is_regular_file(path)) {
        plan.missing_images.push_back(path);
        if (options.allow_missing_files) continue;  // the next best source takes its place
      }
      plan.sources.push_back(source);
    }
    if (!options.allow_missing_files && !plan.missing_images.empty()) {
      throw std::runtime_error(plan.missing_images.front() + ": the image of a source view is missing");
    }
    if (plan.sources.empty()) {
      throw std::runtime_error(plan.missing_images.empty()
                                   ? "no source views (it shares no sparse points with any other view)"
                                   : "no source views with images on disk");
    }
    plan.range = ComputeDepthRange(view, workspace.model(), options.depth_range);
  } catch (const std::exception& error) {
    plan.problem = error.what();
  }
  return plan;
}

}  // namespace mvs
