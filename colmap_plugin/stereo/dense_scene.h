// SPDX-License-Identifier: BSD-3-Clause
// What `dense` and `batch` run: the stereo (RunStereo) then COLMAP's fusion of one workspace, or of every scene
// workspace in a folder (Tanks and Temples layout), continuing past a failing scene and ending with a table of
// scenes, points and time.
#pragma once

#include "colmap_plugin/stereo/stereo_runner.h"
#include "fusion_bridge/colmap_fusion.h"

#include <cstddef>
#include <string>

namespace mvs {

struct SceneResult {
  std::string name;
  bool ok = false;
  size_t views_done = 0, views_skipped = 0, views_failed = 0;
  size_t num_points = 0;
  double seconds = 0;
  std::string error;
};

// Stereo then fusion of one workspace; fusion runs only on the maps that exist (failed views are left out). Errors
// are caught into the result (and printed), so that a batch goes on.
SceneResult RunDenseScene(StereoOptions stereo, StereoFusionOptions fusion, const std::string& workspace_path);

// RunDenseScene over every sub-folder of `root` with a sparse/ folder, in name order, then the table. Returns the
// exit status: 0 when every scene is done, 2 when one is not; throws when `root` holds no scene.
int RunDenseBatch(const StereoOptions& stereo, const StereoFusionOptions& fusion, const std::string& root);

}  // namespace mvs
