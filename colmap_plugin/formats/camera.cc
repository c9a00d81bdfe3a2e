// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/camera.h"

#include <stdexcept>
#include <string>

namespace mvs {

Eigen::Matrix<double, 3, 4> PinholeCamera::P() const {
  Eigen::Matrix<double, 3, 4> Rt;
  Rt << R, t;
  return K * Rt;
}

PinholeCamera PinholeCamera::ScaledTo(int new_width, int new_height) const {
  PinholeCamera scaled;
  scaled.width = new_width;
  scaled.height = new_height;
  scaled.K = ScaleIntrinsics(K, width, height, new_width, new_height);
  scaled.R = R;
  scaled.t = t;
  return scaled;
}

Eigen::Vector3d PinholeCamera::BackprojectToCamera(double col, double row, double depth) const {
  const double x = (col - K(0, 2) - K(0, 1) * (row - K(1, 2)) / K(1, 1)) / K(0, 0);
  const double y = (row - K(1, 2)) / K(1, 1);
  return Eigen::Vector3d(x * depth, y * depth, depth);
}

Eigen::Vector3d PinholeCamera::BackprojectToWorld(double col, double row, double depth) const {
  return R.transpose() * (BackprojectToCamera(col, row, depth) - t);
}

Eigen::Vector3d PinholeCamera::ProjectWorld(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d camera = R * world + t;
  const Eigen::Vector3d pixel = K * camera;
  return Eigen::Vector3d(pixel.x() / pixel.z(), pixel.y() / pixel.z(), camera.z());
}

void ResampleNearest(const float* source, int source_width, int source_height, float* out, int width, int height) {
  for (int r = 0; r < height; ++r) {
    const float* source_row = source + static_cast<size_t>(NearestSourcePixel(r, source_height, height)) * source_width;
    float* out_row = out + static_cast<size_t>(r) * width;
    for (int c = 0; c < width; ++c) out_row[c] = source_row[NearestSourcePixel(c, source_width, width)];
  }
}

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

}  // namespace mvs
