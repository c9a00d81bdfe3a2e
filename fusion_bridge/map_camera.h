// SPDX-License-Identifier: BSD-3-Clause
// The camera of a depth / normal map that may be smaller than its image. Fusion scales K: pixel (c, r) of a
// w x h map is image coordinate (c * W / w, r * H / h), with no half-pixel shift, so K_map = diag(w/W, h/H, 1) K.
#pragma once

#include "colmap_plugin/formats/workspace.h"

#include <Eigen/Core>

namespace mvs {

// Intrinsics of a map_width x map_height map of an image_width x image_height image.
Eigen::Matrix3d ScaleIntrinsics(const Eigen::Matrix3d& K, int image_width, int image_height, int map_width,
                                int map_height);

struct MapCamera {
  int width = 0;  // of the map
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // for map pixels
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // world-to-camera
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  // The view's camera for a map of the given size.
  static MapCamera FromView(const View& view, int map_width, int map_height);

  // Camera-frame point of map pixel (col, row) at z = depth.
  Eigen::Vector3d BackprojectToCamera(double col, double row, double depth) const;
  Eigen::Vector3d BackprojectToWorld(double col, double row, double depth) const;
  // Map coordinates (col, row) and depth z of a world point; z <= 0 is behind the camera.
  Eigen::Vector3d ProjectWorld(const Eigen::Vector3d& world) const;
};

}  // namespace mvs
