// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/stereo_finish.h"

#include "colmap_plugin/formats/file_lock.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/option_values.h"
#include "colmap_plugin/stereo/stereo_view_maps.h"
#include "fusion_bridge/colmap_fusion.h"
#include "fusion_bridge/filter_record.h"
#include "fusion_bridge/geometric_filter.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <vector>

namespace mvs {
namespace {

namespace fs = std::filesystem;

// The geometric maps of `names` read back whole (the filter record says what made them); counts their depths.
bool GeometricMapsReadBack(const Workspace& workspace, const std::vector<std::string>& names, size_t* num_depths) {
  *num_depths = 0;
  for (const std::string& name : names) {
    const std::string depth_path = workspace.DepthMapPath(name, "geometric");
    const std::string normal_path = workspace.NormalMapPath(name, "geometric");
    if (!fs::exists(depth_path) || !fs::exists(normal_path)) return false;
    try {
      const MatFile depth = ReadMatFile(depth_path, 1);
      const MatFile normals = ReadMatFile(normal_path, 3);
      if (normals.width() != depth.width() || normals.height() != depth.height()) return false;
      for (float d : depth.data()) *num_depths += d > 0;
    } catch (const std::exception&) {
      return false;
    }
  }
  return true;
}

}  // namespace

void FinishWorkspace(const Workspace& workspace, const std::vector<PatchMatchEntry>& all_entries,
                     const std::map<std::string, StereoViewPlan>& plans, const std::set<std::string>& selected,
                     const std::set<std::string>& busy, const StereoOptions& options, StereoReport* report) {
  // One run at a time: shards that finish together would otherwise filter twice.
  const FileLock lock = FileLock::Acquire((fs::path(workspace.StereoPath()) / "locks" / "workspace.lock").string());
  std::vector<size_t> with_maps;  // view indices
  std::set<std::string> names_with_maps;
  std::vector<std::string> pending, without_maps;
  for (const PatchMatchEntry& entry : all_entries) {
    const StereoViewPlan& plan = plans.at(entry.reference);
    if (HasPhotometricDepth(workspace, entry.reference)) {
      with_maps.push_back(plan.view_index);
      names_with_maps.insert(entry.reference);
    } else if (!plan.problem.empty()) {
      if (!plan.allowed_missing) without_maps.push_back(entry.reference + ": " + plan.problem);
    } else if (busy.count(entry.reference)) {
      pending.push_back(entry.reference);
    } else if (const std::string failure = RecordedFailure(workspace, entry.reference); !failure.empty()) {
      // Failed in this run or in another: no run will make it by waiting, so it does not hold the workspace up.
      without_maps.push_back(entry.reference + ": failed: " + failure);
    } else if (!selected.count(entry.reference)) {
      pending.push_back(entry.reference);
    }
  }
  // Views no run can make count against the run that completes the workspace, not against a shard that did
  // its own part.
  if (pending.empty()) report->views_without_maps = without_maps;
  if (!pending.empty()) {
    report->geometric_filter_note =
        std::to_string(pending.size()) + " views have no maps yet (" + JoinFirst(pending, 5) +
        "): they belong to other runs (shards, --first_view ranges) or one is computing them; the run that "
        "completes the last of them filters every view and writes fusion.cfg";
    return;
  }
  std::sort(with_maps.begin(), with_maps.end());
  std::vector<std::string> names;
  for (const size_t index : with_maps) names.push_back(workspace.view(index).name);
  if (names.empty()) return;  // nothing to filter or fuse
  if (const std::string mixed = MixedMapSettings(workspace, names); !mixed.empty()) {
    report->geometric_filter_error = mixed;
    return;
  }
  if (!options.geom_consistency) {
    report->fused_views = WriteWorkspaceFusionConfig(workspace, "photometric", names);
    report->fusion_input_type = "photometric";
    return;
  }
  const bool computed = report->Count(StereoViewReport::Status::kDone) > 0;
  GeometricFilterOptions geometric = options.geometric;
  // More sweeps than the default's: their further kinds are candidates too, or sweep_3 and on would be written
  // and never read.
  const size_t num_sweeps = options.NumSweepMapKinds();
  if (num_sweeps > kDefaultNumSweepCandidates &&
      geometric.alternative_types == CandidateMapKinds(kDefaultNumSweepCandidates)) {
    geometric.alternative_types = CandidateMapKinds(num_sweeps);
  }
  geometric.image_names = names;
  geometric.input_type = "photometric";
  geometric.output_type = "geometric";
  geometric.use_photometric_filter = false;  // the photometric maps were filtered when written
  // Up to date: made from these photometric maps (their digests) by a filter with these options (its record).
  const std::string other_options = computed ? "" : FilterRecordMismatch(workspace, geometric, names);
  if (!computed && other_options.empty() && GeometricMapsReadBack(workspace, names, &report->num_geometric_depths)) {
    std::cout << "\nGeometric maps of all " << names.size() << " views are up to date" << std::endl;
  } else {
    if (!other_options.empty()) std::cout << "\nRe-filtering: " << other_options << std::endl;
    std::cout << "\nGeometric consistency filter (" << names.size() << " views)" << std::endl;
    try {
      report->num_geometric_depths = 0;
      for (const auto& view : GeometricFilter(workspace, geometric).views)
        report->num_geometric_depths += view.num_kept;
    } catch (const std::exception& error) {
      report->geometric_filter_error = error.what();
      return;
    }
  }
  report->geometric_filter_ran = true;
  report->fused_views = WriteWorkspaceFusionConfig(workspace, "geometric", names);
  report->fusion_input_type = "geometric";
  // Views checked against fewer sources than the network used, because some have no maps.
  if (names.size() < all_entries.size()) {
    for (const std::string& name : names) {
      std::vector<std::string> without;
      for (const ScoredView& source : plans.at(name).sources) {
        if (!names_with_maps.count(source.name)) without.push_back(source.name);
      }
      if (!without.empty()) {
        report->views_missing_sources.push_back(name + ": its sources " + JoinFirst(without, 5) +
                                                " have no maps (filtered against the others)");
      }
    }
  }
}

}  // namespace mvs
