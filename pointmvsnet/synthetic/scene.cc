// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mvs {

std::vector<std::string> SceneKinds() { return {"object_ring", "room", "facade", "terrain"}; }

void SceneOptions::Check() const {
  auto fail = [](const std::string& message) { throw std::runtime_error("Scene options: " + message); };
  const auto kinds = SceneKinds();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) {
    fail("unknown kind '" + kind + "' (expected object_ring, room, facade or terrain)");
  }
  if (trajectory != "auto" && trajectory != "ring" && trajectory != "hemisphere" && trajectory != "free") {
    fail("unknown trajectory '" + trajectory + "' (expected auto, ring, hemisphere or free)");
  }
  if ((trajectory == "ring" || trajectory == "hemisphere") && kind != "object_ring") {
    fail("trajectory '" + trajectory + "' needs kind object_ring (other kinds use auto or free)");
  }
  if (num_views < 1 || num_views > 100000) fail("num_views must be in [1, 100000], got " + std::to_string(num_views));
  if (width < 16 || height < 16 || width > 16384 || height > 16384) {
    fail("width and height must be in [16, 16384], got " + std::to_string(width) + "x" + std::to_string(height));
  }
  if (!(fov_deg > 5.0 && fov_deg < 150.0)) fail("fov_deg must be in (5, 150), got " + std::to_string(fov_deg));
  if (!(ring_arc_deg > 0.0 && ring_arc_deg <= 360.0)) fail("ring_arc_deg must be in (0, 360]");
  if (supersampling < 1 || supersampling > 8) fail("supersampling must be in [1, 8]");
  TextureSplitFromName(texture_split);
  if (max_texture_size < 128 || max_texture_size > 8192) fail("max_texture_size must be in [128, 8192]");
  if (num_textures < 1 || num_textures > 1000) fail("num_textures must be in [1, 1000]");
  if (!(exposure_variation >= 0.0 && exposure_variation < 0.9)) fail("exposure_variation must be in [0, 0.9)");
  if (!(specular >= 0.0 && specular <= 10.0)) fail("specular must be in [0, 10]");
  if (!(noise_sigma >= 0.0 && noise_sigma <= 255.0)) fail("noise_sigma must be in [0, 255]");
  if (!(blur_sigma >= 0.0 && blur_sigma <= 100.0)) fail("blur_sigma must be in [0, 100]");
}

SceneCamera SceneCamera::LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target) {
  const Eigen::Vector3d forward = (target - center).normalized();
  Eigen::Vector3d up(0, 0, 1);
  // Looking (nearly) straight up or down: any horizontal right vector will do.
  if (std::abs(forward.dot(up)) > 0.999) up = Eigen::Vector3d(0, 1, 0);
  const Eigen::Vector3d right = forward.cross(up).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  SceneCamera camera;
  camera.R.row(0) = right.transpose();
  camera.R.row(1) = down.transpose();
  camera.R.row(2) = forward.transpose();
  camera.t = -camera.R * center;
  return camera;
}

}  // namespace mvs
