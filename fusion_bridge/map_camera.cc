// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/map_camera.h"

#include <Eigen/Dense>

#include <stdexcept>
#include <string>

namespace mvs {

Eigen::Matrix3d ScaleIntrinsics(const Eigen::Matrix3d& K, int image_width, int image_height, int map_width,
                                int map_height) {
  if (image_width <= 0 || image_height <= 0 || map_width <= 0 || map_height <= 0) {
    throw std::runtime_error("ScaleIntrinsics: sizes must be positive (image " + std::to_string(image_width) + "x" +
                             std::to_string(image_height) + ", map " + std::to_string(map_width) + "x" +
                             std::to_string(map_height) + ")");
  }
  Eigen::Matrix3d scaled = K;
  scaled.row(0) *= static_cast<double>(map_width) / image_width;
  scaled.row(1) *= static_cast<double>(map_height) / image_height;
  return scaled;
}

MapCamera MapCamera::FromView(const View& view, int map_width, int map_height) {
  MapCamera camera;
  camera.width = map_width;
  camera.height = map_height;
  camera.K = ScaleIntrinsics(view.K, view.width, view.height, map_width, map_height);
  camera.R = view.R;
  camera.t = view.t;
  return camera;
}

Eigen::Vector3d MapCamera::BackprojectToCamera(double col, double row, double depth) const {
  const double x = (col - K(0, 2) - K(0, 1) * (row - K(1, 2)) / K(1, 1)) / K(0, 0);
  const double y = (row - K(1, 2)) / K(1, 1);
  return Eigen::Vector3d(x * depth, y * depth, depth);
}

Eigen::Vector3d MapCamera::BackprojectToWorld(double col, double row, double depth) const {
  return R.transpose() * (BackprojectToCamera(col, row, depth) - t);
}

Eigen::Vector3d MapCamera::ProjectWorld(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d camera = R * world + t;
  const Eigen::Vector3d pixel = K * camera;
  return Eigen::Vector3d(pixel.x() / pixel.z(), pixel.y() / pixel.z(), camera.z());
}

}  // namespace mvs
