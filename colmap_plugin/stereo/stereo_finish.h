// SPDX-License-Identifier: BSD-3-Clause
// The end of every patch_match_stereo run: whichever run completes the workspace's last view filters every view
// (or finds the filtered maps up to date) and writes fusion.cfg, so shards and ranges need no final step.
#pragma once

#include "colmap_plugin/formats/workspace.h"
#include "colmap_plugin/stereo/stereo_runner.h"
#include "view_selection/stereo_view_plan.h"

#include <map>
#include <set>
#include <string>

namespace mvs {

// The end of every run: when no view is left to other runs, filter every view that has maps (whichever run
// gets here last does it, so shards and ranges need no final step) and list them in fusion.cfg.
void FinishWorkspace(const Workspace& workspace, const std::vector<PatchMatchEntry>& all_entries,
                     const std::map<std::string, StereoViewPlan>& plans, const std::set<std::string>& selected,
                     const std::set<std::string>& busy, const StereoOptions& options, StereoReport* report);

}  // namespace mvs
