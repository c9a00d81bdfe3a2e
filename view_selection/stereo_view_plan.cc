// SPDX-License-Identifier: BSD-3-Clause
#include "view_selection/stereo_view_plan.h"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <stdexcept>

namespace mvs {

StereoViewPlan PlanStereoView(const Workspace& workspace, const PatchMatchEntry& entry,
                              const StereoViewPlanOptions& options) {
  namespace fs = std::filesystem;
  StereoViewPlan plan;
  plan.view_index = workspace.ViewIndex(entry.reference);
  const View& view = workspace.view(plan.view_index);
  // With allow_missing_files an image no decoder accepts (zero bytes, another file's bytes) counts as missing, so that
  // the next best source takes its place; without it such an image fails the views that read it.
  const auto usable = [&](const std::string& path) {
    return fs::is_regular_file(path) && (!options.allow_missing_files || cv::haveImageReader(path));
  };
  try {
    if (!usable(view.image_path)) {
      plan.missing_images.push_back(view.image_path);
      plan.allowed_missing = options.allow_missing_files;
      throw std::runtime_error(view.image_path + ": its image is missing" +
                               (fs::is_regular_file(view.image_path) ? " (not an image a decoder reads)" : ""));
    }
    for (const ScoredView& source : SelectSourceViews(workspace, entry).sources) {
      if (static_cast<int>(plan.sources.size()) >= options.max_sources) break;
      const std::string& path = workspace.view(source.view_index).image_path;
      if (!usable(path)) {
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
