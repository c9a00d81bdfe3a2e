// SPDX-License-Identifier: BSD-3-Clause
// Shared steps of the end-to-end tests: a rendered scene taken through COLMAP's own SfM into a dense
// workspace, ground-truth depth written as stereo maps, and the ground-truth clouds to score against.
#pragma once

#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/ply.h"
#include "colmap_plugin/formats/workspace.h"

#include <Eigen/Core>

#include <cstdlib>
#include <string>
#include <vector>

namespace mvs {

struct E2EScene {
  std::string scene_path;      // rendered scene (images/, sparse/ without points, gt/)
  std::string workspace_path;  // dense workspace after COLMAP SfM + image_undistorter (with gt/)
  double extent = 0;           // bounding-box diagonal of the scene (gt/scene_info.txt)
  std::string sfm_log;         // what the SfM script printed
};

// Renders `kind` with `seed` and runs scripts/sparse_from_known_poses.sh on it; throws with the log on failure.
E2EScene MakeE2EScene(const std::string& root, const std::string& kind, uint64_t seed, int num_views, int width,
                      int height);

// Ground-truth depth of a view (gt/depth_maps/<name>.bin of the workspace).
MatFile ReadGroundTruthDepth(const Workspace& workspace, const std::string& name);

// The surface the cameras see: every `stride`-th pixel of every ground-truth depth map, back-projected.
std::vector<Eigen::Vector3f> GroundTruthVisibleCloud(const Workspace& workspace, int stride);

// Runs a shell command, returning its exit status and appending its output to *log.
int RunShell(const std::string& command, std::string* log);

#ifdef MVS_BINARY_ROOT
// The colmap_pointmvsnet the end-to-end tests run: this build's, or the one MVS_PLUGIN_BINARY names, so that a
// regression test can be shown to fail on an older build (MVS_PLUGIN_BINARY=old/colmap_pointmvsnet ctest ...).
inline std::string PluginBinary() {
  const char* chosen = std::getenv("MVS_PLUGIN_BINARY");
  return chosen != nullptr && *chosen != '\0'
             ? std::string(chosen)
             : std::string(MVS_BINARY_ROOT) + "/colmap_plugin/commands/colmap_pointmvsnet";
}
#endif

}  // namespace mvs

namespace mvs {

// A dense workspace made without COLMAP, for fast command tests: a rendered scene's images, its exact
// cameras, and sparse points sampled from the ground-truth depth (each with the track of every view that
// sees it unoccluded), stereo/patch-match.cfg with "__auto__, N". gt/ is copied in as well.
struct SyntheticWorkspaceOptions {
  std::string kind = "object_ring";
  uint64_t seed = 5;
  int num_views = 5;
  int width = 128;
  int height = 96;
  double ring_arc_deg = 360.0;  // azimuth span of the cameras (a narrower arc gives stereo-sized baselines)
  int point_stride = 8;         // a sparse point every point_stride pixels of every view
  int auto_count = 4;
};
std::string MakeSyntheticWorkspace(const std::string& root, const SyntheticWorkspaceOptions& options = {});

}  // namespace mvs
