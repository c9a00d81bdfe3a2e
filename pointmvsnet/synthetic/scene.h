// SPDX-License-Identifier: BSD-3-Clause
// A synthetic multi-view scene with ground truth: its options, mesh, materials, light and cameras.
// Cameras follow COLMAP: X_cam = R X_world + t, x right, y down, z forward (depth), PINHOLE intrinsics.
#pragma once

#include "pointmvsnet/synthetic/texture_library.h"
#include "pointmvsnet/synthetic/triangle_mesh.h"

#include "colmap_plugin/formats/camera.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mvs {

// Kinds of scenes GenerateScene can build.
//   object_ring: an object cluster (boxes, spheres, thin poles, occluders) on a ground plane, seen from a
//                DTU-like ring / hemisphere of cameras;
//   room:        an interior with walls, floor, ceiling and furniture, cameras moving inside;
//   facade:      a building front with windows, balconies and pillars, cameras walking along the street;
//   terrain:     a height field with rocks and trees seen from a flight path (large depth range).
std::vector<std::string> SceneKinds();

struct SceneOptions {
  std::string kind = "object_ring";
  uint64_t seed = 1;
  int num_views = 20;
  int width = 640;
  int height = 480;
  double fov_deg = 55.0;  // horizontal field of view
  // auto (the kind's own path), ring, hemisphere (object_ring only) or free (a smooth random path).
  std::string trajectory = "auto";
  double ring_arc_deg = 360.0;         // azimuth span of ring cameras
  int supersampling = 3;               // s x s colour samples a pixel
  std::string texture_split = "test";  // train | validation | test | all
  std::string texture_dirs;            // comma-separated folders; empty = DefaultTextureDirs()
  int max_texture_size = 1024;
  int num_textures = 10;             // photos picked for one scene
  double exposure_variation = 0.15;  // per-view gain uniformly in [1 - v, 1 + v]
  double specular = 0.0;             // Blinn-Phong strength (0 = Lambertian only)
  double noise_sigma = 0.0;          // Gaussian image noise, 8-bit units
  double blur_sigma = 0.0;           // Gaussian blur of the image, pixels

  // Throws std::runtime_error naming the first bad option.
  void Check() const;
};

// A PINHOLE camera (K's fx, fy, cx, cy) with its pose, image name and photometric setting.
struct SceneCamera : PinholeCamera {
  std::string name;       // image name, e.g. "000000.png"
  double exposure = 1.0;  // gain applied to the rendered radiance
  uint64_t noise_seed = 0;

  // Camera looking from `center` at `target` with world +z up (image y points down).
  static SceneCamera LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target);
};

struct Material {
  int texture = 0;  // index into Scene::textures
  Eigen::Vector3f tint{1, 1, 1};
  float specular = 0;
  float shininess = 40;
};

struct Lighting {
  Eigen::Vector3d direction{0, 0, 1};  // unit, from the surface towards the light (world)
  Eigen::Vector3f ambient{0.4f, 0.4f, 0.4f};
  Eigen::Vector3f diffuse{0.7f, 0.7f, 0.7f};
};

struct Scene {
  SceneOptions options;
  TriangleMesh mesh;
  std::vector<Material> materials;
  std::vector<std::shared_ptr<const Texture>> textures;
  std::vector<SceneCamera> cameras;
  Lighting lighting;
  Eigen::Vector3f background{0.6f, 0.65f, 0.7f};  // colour where no surface is hit (depth 0)
};

}  // namespace mvs
