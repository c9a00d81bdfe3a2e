// SPDX-License-Identifier: BSD-3-Clause
// A view's maps in the workspace: whether they are done and what made them (their record), whether shards made them
// alike, writing them (depth last, so that a view counts as done only when all its files are whole), and the record
// of a view that failed.
#pragma once

#include "colmap_plugin/formats/map_record.h"
#include "colmap_plugin/formats/workspace.h"
#include "colmap_plugin/stereo/stereo_runner.h"
#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/methods/plane_sweep_stereo.h"
#include "view_selection/depth_range.h"
#include "view_selection/stereo_view_plan.h"

#include <string>
#include <vector>

namespace mvs {

// The SHA-256 of the network's base weights ("" for a method without weights, or when the file is missing: creating
// the method then says what is wrong).
std::string WeightsSha256(const StereoOptions& options);

// What the view's maps must have been made with to count as done (stereo_map_record.h): the options, the weights,
// the processing size, its sources and depth range.
MapRecord ViewMapRecord(const Workspace& workspace, const StereoViewPlan& plan, const StereoOptions& options,
                        const std::string& weights_sha256);

// Whether the view's maps came from import_depth_maps (its record says so): they are kept, not recomputed.
bool HasImportedMaps(const Workspace& workspace, const std::string& name);

// "" when the view's maps are whole and were made as `wanted` says (its record), else why not. Imported maps
// (import_depth_maps) count as made when their depth and normal maps are whole: no confidence map comes with them.
std::string ProblemWithViewMaps(const Workspace& workspace, const std::string& name, const MapRecord& wanted);

// The settings that made the maps of `names` differ between two views (shards run with other options): "" when
// they agree, else the two views and what differs. Per-view settings (sources, range, size) and imported maps
// are not compared.
std::string MixedMapSettings(const Workspace& workspace, const std::vector<std::string>& names);

// Whether the view's photometric depth map exists (the last of its maps to be written).
bool HasPhotometricDepth(const Workspace& workspace, const std::string& name);

// The plane sweep candidates of a view, one per entry of `candidates` (SweepMapKind's order), in one pass
// that shares the warps (PlaneSweepStereoWindows) while what it holds fits in 1 GiB, else one pass per window. Two
// entries whose windows round to one size at this image size share one sweep.
std::vector<DepthEstimate> SweepCandidates(const InputView& reference, const std::vector<InputView>& sources,
                                           const DepthRange& range, const View& view, const StereoOptions& options,
                                           const std::vector<PlaneSweepOptions>& candidates);

struct WrittenMaps {
  size_t num_valid = 0;
  int width = 0, height = 0;
  double refinement_seconds = 0, refined_fraction = 0;  // of the photometric refinement, when it ran
};

// Confidence, normals, candidates and `record` first, depth last (the old depth map removed before them): a view
// counts as done only once its depth map exists, and every file is renamed into place whole. `refine`: the method's
// maps get the photometric refinement.
// `sweeps`: the plane sweep's estimates of the same view, written as the filter's further candidates
// SweepMapKind(first_sweep), SweepMapKind(first_sweep + 1), ...
WrittenMaps WriteViewMaps(const Workspace& workspace, const View& view, const DepthEstimate& estimate,
                          const StereoOptions& options, bool refine, const InputView& reference,
                          const std::vector<InputView>& sources, const std::vector<DepthEstimate>& sweeps,
                          size_t first_sweep, const MapRecord& record);

// Why the last run that tried a view failed: written when a view fails and removed when its maps are written, so
// that the run completing the workspace (another shard, a later range) counts it as failed, not as pending.
std::string FailureRecordPath(const Workspace& workspace, const std::string& name);

// Writes the view's failure record with `reason`.
void RecordFailure(const Workspace& workspace, const std::string& name, const std::string& reason);

// The recorded reason, or "" when the view has no failure record.
std::string RecordedFailure(const Workspace& workspace, const std::string& name);

}  // namespace mvs
