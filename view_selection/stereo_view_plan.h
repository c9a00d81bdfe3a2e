// SPDX-License-Identifier: BSD-3-Clause
// What dense stereo needs of one patch-match.cfg entry before any image is read: its sources (with images on
// disk) and its depth range, or why it cannot be computed. patch_match_stereo plans every view with it, and the
// statistics adaptation (pointmvsnet/training/workspace_samples.h) samples the same views, sources and ranges.
#pragma once

#include "colmap_plugin/formats/workspace.h"
#include "view_selection/depth_range.h"
#include "view_selection/view_score.h"

#include <string>
#include <vector>

namespace mvs {

struct StereoViewPlanOptions {
  int max_sources = 4;  // at most this many of the selected sources, best first
  DepthRangeOptions depth_range;
  // COLMAP's allow_missing_files: a source whose image is missing or unreadable (no decoder takes it) is replaced by
  // the next best, and a reference whose image is missing is marked `allowed_missing` (skipped, not failed).
  bool allow_missing_files = false;
};

struct StereoViewPlan {
  size_t view_index = 0;            // into Workspace::views()
  std::vector<ScoredView> sources;  // those stereo uses, best first
  DepthRange range;
  std::vector<std::string> missing_images;
  std::string problem;           // "" = computable
  bool allowed_missing = false;  // the problem is its missing image, and allow_missing_files says skip it
};

// Never throws for a view's own problem: it is returned in `problem` (an entry the workspace does not hold throws).
StereoViewPlan PlanStereoView(const Workspace& workspace, const PatchMatchEntry& entry,
                              const StereoViewPlanOptions& options);

}  // namespace mvs
