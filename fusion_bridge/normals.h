// SPDX-License-Identifier: BSD-3-Clause
// Normal maps from depth maps, in the camera frame and facing the camera (n . ray < 0), as fusion expects.
#pragma once

#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/workspace.h"

#include <Eigen/Core>

namespace mvs {

struct NormalMapOptions {
  // Each normal is the least-squares plane through the back-projected pixels of the (2 r + 1)^2 window around
  // it (r = window_radius): r = 1 follows the depth closely, larger windows average the depth's noise (fusion
  // compares normals across views, max_normal_error 10 degrees by default). r = 8 sampled every second pixel was
  // the real validation's best for the network and the plane sweep alike (docs/quality.md).
  int window_radius = 8;
  // A window pixel whose depth differs from the centre's by more than this fraction lies across a depth edge
  // and is not used. A pixel whose usable window pixels do not span both image directions gets a zero normal,
  // which makes fusion drop it.
  double max_relative_depth_difference = 0.05;
  // Every window_step-th row and column of the window enters the fit (the centre's always do; 1: every pixel;
  // at most window_radius): a wide window at a fraction of the cost, as COLMAP's PatchMatch samples its windows.
  int window_step = 2;

  void Check() const;
};

// `depth`: one channel, depth <= 0 invalid. `K`: intrinsics of the map's own pixels (ScaleIntrinsics when the
// map is smaller than its image). Returns a 3-channel map of unit normals (zero where none can be computed).
MatFile ComputeNormalMap(const MatFile& depth, const Eigen::Matrix3d& K, const NormalMapOptions& options = {});

// Sets the normal to zero wherever `depth` is invalid (<= 0); sizes must match.
void MaskNormalMap(const MatFile& depth, MatFile* normals);

// Writes the normal map of every view of `workspace` that has a depth map of `type` but no normal map of it
// (COLMAP's fusion aborts on a missing one), computed from the depth; returns how many it wrote.
int WriteMissingNormalMaps(const Workspace& workspace, const std::string& type, const NormalMapOptions& options);

}  // namespace mvs
