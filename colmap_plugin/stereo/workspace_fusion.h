// SPDX-License-Identifier: BSD-3-Clause
// What `geometric_filter` and `fusion` run on a workspace: the check that every view has maps, the geometric filter
// (or the missing normals), stereo/fusion.cfg, then COLMAP's stereo_fusion; each step prints what it did, as COLMAP
// prints its own.
#pragma once

#include "colmap_plugin/formats/workspace.h"
#include "fusion_bridge/colmap_fusion.h"
#include "fusion_bridge/geometric_filter.h"

#include <string>

namespace mvs {

// Says how many views of patch-match.cfg have `type` depth maps, naming the first views without. False when some
// lack them and partial results were not asked for (the commands then exit 2, having written nothing): a cloud of
// 3 views out of 20 must not pass for the workspace's.
bool CheckEveryViewHasMaps(const Workspace& workspace, const std::string& type, bool allow_partial);

// "Geometric filter kept K of N depths (P %) in V views" and the elapsed time.
void PrintGeometricFilterSummary(const GeometricFilterResult& result);

// The geometric filter of every view and stereo/fusion.cfg for its output. Returns the exit status: 0, or 2 when
// views lack maps and `allow_partial` is false (nothing written).
int FilterWorkspace(const std::string& workspace_path, const GeometricFilterOptions& filter, bool allow_partial);

struct WorkspaceFusionOptions {
  std::string workspace_path;
  // true: the geometric filter into its output maps, which are fused; false: the input maps as they are (normals
  // computed where missing).
  bool geometric = true;
  bool allow_partial = false;
  GeometricFilterOptions filter;
  StereoFusionOptions
      fusion;  // workspace_path, input_type and an empty output_path (<workspace>/fused.ply) are set here
};

// COLMAP is checked to run before any map changes; then the filter (or the normals), stereo/fusion.cfg and COLMAP's
// stereo_fusion. Returns the exit status as FilterWorkspace; throws on a failed fusion (the previous cloud stays).
int FuseWorkspace(WorkspaceFusionOptions options);

}  // namespace mvs
