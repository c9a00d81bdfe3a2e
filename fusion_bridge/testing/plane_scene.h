// SPDX-License-Identifier: BSD-3-Clause
// Test-only: an analytic dense workspace, a textured plane seen by a few PINHOLE cameras, with exact depth
// maps, sparse points with tracks and images, so filters and COLMAP's fusion can be checked against the truth.
#pragma once

#include "colmap_plugin/formats/camera.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/sparse_model.h"

#include <Eigen/Core>

#include <string>

namespace mvs {
namespace testing {

// The plane normal . X = offset.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d(0.15, -0.1, -1.0).normalized();
  double offset = -10.0;  // about 10 units in front of cameras at z ~ 0 looking down +z

  double SignedDistance(const Eigen::Vector3d& x) const { return normal.dot(x) - offset; }
};

struct PlaneSceneOptions {
  int num_views = 3;
  int width = 160;  // image size
  int height = 120;
  double focal = 140.0;
  double baseline = 0.8;  // spacing of the camera centres along x
  int map_width = 0;      // depth map size; 0 = the image size
  int map_height = 0;
  int num_sparse_points = 300;
  unsigned seed = 7;
  Plane plane;
};

// Cameras at (i - (n-1)/2) * baseline along x (small jitter in y), each looking at the plane point in front
// of the middle camera; sparse points on the plane observed by every view that sees them (kept if >= 2).
SparseModel MakePlaneSceneModel(const PlaneSceneOptions& options);

// Exact depth (z in the camera) of the plane at every map pixel, 0 where the ray misses it.
MatFile RenderPlaneDepth(const PinholeCamera& camera, const Plane& plane);

// Writes images/<name>.png, sparse/*.bin and stereo/depth_maps/<name>.photometric.bin into `dir`
// (no normal maps, no fusion.cfg). Image names are view_<i>.png.
SparseModel WritePlaneWorkspace(const std::string& dir, const PlaneSceneOptions& options);

}  // namespace testing
}  // namespace mvs
