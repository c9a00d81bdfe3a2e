// SPDX-License-Identifier: BSD-3-Clause
// Writes a rendered synthetic scene as a folder:
//   images/<name>                    colour images (PNG)
//   sparse/{cameras,images,points3D}.txt   the exact cameras as a COLMAP model (PINHOLE, no 3D points)
//   gt/depth_maps/<name>.bin         exact depth, COLMAP matrix format, 1 channel, 0 where no surface
//   gt/normal_maps/<name>.bin        camera-frame normals facing the camera, 3 channels
//   gt/mesh.ply                      the scene mesh in world coordinates (binary PLY)
//   gt/scene_info.txt                kind, seed, bounding box, extent, depth range, textures
#pragma once

#include "colmap_plugin/formats/sparse_model.h"
#include "pointmvsnet/synthetic/renderer.h"
#include "pointmvsnet/synthetic/scene.h"

#include <functional>
#include <string>

namespace mvs {

// The scene's cameras as a COLMAP model: one PINHOLE camera (id 1) per distinct intrinsics, image ids 1..N
// in camera order, poses exact, no 3D points.
SparseModel SceneSparseModel(const Scene& scene);

// A point or a vector as gt/scene_info.txt writes it ("x y z", 9 significant digits), for every writer of that file.
std::string Vector3Text(const Eigen::Vector3d& v);

struct SceneFolderSummary {
  double depth_min = 0;  // over all valid ground-truth depths of all views
  double depth_max = 0;
  double render_seconds = 0;  // total time in RenderView
};

// Called after each view: index (0-based), count, the camera, seconds its rendering took.
using SceneProgress = std::function<void(int index, int count, const SceneCamera& camera, double seconds)>;

// Renders every camera and writes the folder (created if needed; files written atomically).
SceneFolderSummary WriteSceneFolder(const Scene& scene, const std::string& path, const SceneProgress& progress = {});

}  // namespace mvs
