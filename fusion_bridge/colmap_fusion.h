// SPDX-License-Identifier: BSD-3-Clause
// Fusion of the depth / normal maps into a point cloud by COLMAP's own `colmap stereo_fusion`, run as a
// subprocess: stereo/fusion.cfg, the options, the exit status and the output are checked, and COLMAP's own
// error text is reported when it fails.
#pragma once

#include "colmap_plugin/formats/workspace.h"

#include <string>
#include <vector>

namespace mvs {

struct StereoFusionOptions {
  std::string colmap_path = "colmap";  // the executable: a path, or a name on PATH
  std::string workspace_path;
  std::string output_path;               // fused.ply; its folder is created (COLMAP aborts without it)
  std::string input_type = "geometric";  // photometric | geometric
  // --StereoFusion.* (COLMAP's defaults in brackets). Learned depth comes from few views, so a point needs
  // fewer supporting pixels than COLMAP's default [5], which fuses nothing with 3 views.
  int min_num_pixels = 3;
  int max_num_pixels = 10000;
  int max_traversal_depth = 100;
  double max_reproj_error = 2.0;
  double max_depth_error = 0.01;
  double max_normal_error = 10.0;
  int check_num_images = 50;
  int max_image_size = -1;
  int num_threads = -1;
  std::string mask_path;      // optional --StereoFusion.mask_path
  bool echo_output = false;   // copy COLMAP's output to stdout as it runs
  size_t min_num_points = 1;  // fewer fused points is a failure

  void Check() const;
};

// Throws, naming the path, unless `<colmap_path> help` runs and says it is COLMAP: checked before any long
// work or any file is touched, so a wrong --colmap_path costs nothing.
void CheckColmapRuns(const std::string& colmap_path);

struct StereoFusionResult {
  size_t num_points = 0;
  std::string log;  // COLMAP's stdout and stderr
  double seconds = 0.0;
  std::vector<std::string> command;  // argv as run
};

// The argv `colmap stereo_fusion ...` for these options (exposed for logs and tests).
std::vector<std::string> StereoFusionCommand(const StereoFusionOptions& options);

// Checks that the workspace has stereo/fusion.cfg, creates the output folder, runs COLMAP and checks that it
// exited with 0 and wrote output_path with >= min_num_points points. Throws std::runtime_error otherwise,
// with the command, the exit status and the tail of COLMAP's output, plus a hint for the usual causes.
StereoFusionResult RunColmapStereoFusion(const StereoFusionOptions& options);

// Writes `names` (or, when empty, every view whose depth and normal maps of `input_type` exist) to
// stereo/fusion.cfg and returns the names written. Unknown names and an empty list are errors.
std::vector<std::string> WriteWorkspaceFusionConfig(const Workspace& workspace, const std::string& input_type,
                                                    const std::vector<std::string>& names = {});

}  // namespace mvs
