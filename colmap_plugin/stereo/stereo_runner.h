// SPDX-License-Identifier: BSD-3-Clause
// The dense stereo job behind `patch_match_stereo`, `dense` and `batch`: for every reference view of a
// workspace, Point-MVSNet depth, confidence and normal maps under COLMAP's names, then the geometric
// filter. Views whose maps exist and read back are skipped, so a killed run resumes; shards split one
// workspace across machines writing into the same folder, and whichever run completes the last views filters
// every view and writes fusion.cfg (docs/usage.md, "On a Slurm cluster").
#pragma once

#include "colmap_plugin/stereo/stereo_options.h"

#include <string>
#include <vector>

namespace mvs {

struct StereoViewReport {
  std::string name;
  // kBusy: another process holds the view (a concurrent run on the same folder) and computes it.
  enum class Status { kDone, kSkipped, kBusy, kFailed } status = Status::kDone;
  std::string message;  // why it failed or was skipped
  double seconds = 0;
  size_t num_valid = 0;  // depth pixels written
};

struct StereoReport {
  std::vector<StereoViewReport> views;  // this run's views
  size_t num_removed_temporaries = 0;   // left by killed runs
  // The workspace's end state, when this run completed it: the filter ran (or its maps were up to date) and
  // fusion.cfg lists `fused_views` of `fusion_input_type` ("" while other runs still have views to do).
  bool geometric_filter_ran = false;
  std::string fusion_input_type;
  std::vector<std::string> fused_views;
  std::string geometric_filter_note;   // why it was deferred, when it was
  std::string geometric_filter_error;  // why it failed, when it did
  // Views of the workspace without maps that no run can make (their image, sources or depth range is
  // missing), and filtered views some of whose sources have no maps: "name: why" lines.
  std::vector<std::string> views_without_maps;
  std::vector<std::string> views_missing_sources;
  size_t num_geometric_depths = 0;  // depths the filter kept, all views
  double seconds = 0;
  size_t Count(StereoViewReport::Status status) const;
  // 0: every view of this run has its maps (and the workspace is filtered, or waits for other runs);
  // 2: some view failed, cannot be made, or the filter failed or kept nothing. (1: RunStereo threw.)
  int ExitCode() const;
};

// Runs the job, printing COLMAP-style progress. Per-view failures are reported, not thrown; problems of
// the whole run throw before any map is written (missing sparse/, bad or empty patch-match.cfg, no views
// selected, an output folder that cannot be written, a missing image a selected view needs, a device that
// does not exist, unreadable weights).
StereoReport RunStereo(const StereoOptions& options);

// The summary table printed at the end (views done, skipped, failed and why).
void PrintStereoReport(const StereoReport& report);

}  // namespace mvs
