// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/testing/plane_scene.h"

#include "colmap_plugin/formats/workspace.h"

#include <Eigen/Dense>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

namespace mvs {
namespace testing {

namespace {

Eigen::Matrix3d LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - center).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();  // image x along world +x
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = z.transpose();
  return R;
}

// Intersection of the ray centre + s * direction with the plane; s <= 0 when it misses.
double RayPlane(const Eigen::Vector3d& center, const Eigen::Vector3d& direction, const Plane& plane) {
  const double denom = plane.normal.dot(direction);
  if (std::abs(denom) < 1e-12) return 0.0;
  return (plane.offset - plane.normal.dot(center)) / denom;
}

cv::Vec3b TextureColor(const Eigen::Vector3d& x) {
  const auto channel = [](double v) { return static_cast<uchar>(std::clamp(v, 0.0, 255.0)); };
  return cv::Vec3b(channel(128 + 90 * std::sin(4.1 * x.x()) * std::cos(3.3 * x.y())),
                   channel(128 + 90 * std::sin(2.7 * x.x() + 1.3 * x.y())),
                   channel(128 + 90 * std::cos(5.2 * x.y() - 0.7 * x.x())));
}

}  // namespace

SparseModel MakePlaneSceneModel(const PlaneSceneOptions& options) {
  SparseModel model;
  const Camera camera = Camera::Pinhole(1, options.width, options.height, options.focal, options.focal,
                                        options.width / 2.0, options.height / 2.0);
  model.cameras[1] = camera;

  // The plane point straight ahead of the origin.
  const Eigen::Vector3d target =
      RayPlane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), options.plane) * Eigen::Vector3d::UnitZ();
  for (int i = 0; i < options.num_views; ++i) {
    const Eigen::Vector3d center((i - (options.num_views - 1) / 2.0) * options.baseline, 0.05 * (i % 2), 0.0);
    Image image;
    image.image_id = static_cast<uint32_t>(i + 1);
    image.camera_id = 1;
    image.name = "view_" + std::to_string(i) + ".png";
    const Eigen::Matrix3d R = LookAt(center, target);
    image.SetPose(R, -R * center);
    model.images[image.image_id] = image;
  }

  std::mt19937 random(options.seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const Eigen::Matrix3d K = camera.K();
  uint64_t next_id = 1;
  for (int attempt = 0;
       attempt < options.num_sparse_points * 4 && next_id <= static_cast<uint64_t>(options.num_sparse_points);
       ++attempt) {
    // A random pixel of the middle view, lifted to the plane.
    const Image& middle = model.images.at(static_cast<uint32_t>(options.num_views / 2 + 1));
    const Eigen::Vector3d ray =
        middle.R().transpose() * (K.inverse() * Eigen::Vector3d((0.5 + 0.5 * uniform(random)) * options.width,
                                                                (0.5 + 0.5 * uniform(random)) * options.height, 1.0));
    const double s = RayPlane(middle.ProjectionCenter(), ray, options.plane);
    if (s <= 0) continue;
    const Eigen::Vector3d xyz = middle.ProjectionCenter() + s * ray;
    Point3D point;
    point.point3D_id = next_id;
    point.xyz = xyz;
    point.rgb = {128, 128, 128};
    std::vector<std::pair<uint32_t, Eigen::Vector2d>> observations;
    for (const auto& [id, image] : model.images) {
      const Eigen::Vector3d in_camera = image.R() * xyz + image.tvec;
      if (in_camera.z() <= 0) continue;
      const Eigen::Vector3d p = K * in_camera;
      const Eigen::Vector2d pixel(p.x() / p.z(), p.y() / p.z());
      if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() > options.width - 1 || pixel.y() > options.height - 1) continue;
      observations.emplace_back(id, pixel);
    }
    if (observations.size() < 2) continue;
    for (const auto& [id, pixel] : observations) {
      Image& image = model.images.at(id);
      point.track.push_back({id, static_cast<uint32_t>(image.points2D.size())});
      image.points2D.push_back(pixel);
      image.point3D_ids.push_back(static_cast<int64_t>(next_id));
    }
    model.points3D[next_id] = point;
    ++next_id;
  }
  return model;
}

MatFile RenderPlaneDepth(const PinholeCamera& camera, const Plane& plane) {
  MatFile depth(camera.width, camera.height, 1, 0.0f);
  const Eigen::Vector3d center = -camera.R.transpose() * camera.t;
  for (int r = 0; r < camera.height; ++r) {
    for (int c = 0; c < camera.width; ++c) {
      // Ray through map pixel (c, r) at unit depth, in world coordinates.
      const Eigen::Vector3d ray = camera.R.transpose() * camera.BackprojectToCamera(c, r, 1.0);
      const double s = RayPlane(center, ray, plane);
      if (s > 0) depth.at(r, c) = static_cast<float>(s);  // ray has unit camera z, so s is the depth
    }
  }
  return depth;
}

SparseModel WritePlaneWorkspace(const std::string& dir, const PlaneSceneOptions& options) {
  const SparseModel model = MakePlaneSceneModel(options);
  WriteSparseModelBinary(model, dir + "/sparse");
  const int map_width = options.map_width > 0 ? options.map_width : options.width;
  const int map_height = options.map_height > 0 ? options.map_height : options.height;
  std::filesystem::create_directories(dir + "/images");
  for (const auto& [id, image] : model.images) {
    View view;
    view.width = options.width;
    view.height = options.height;
    view.K = model.cameras.at(image.camera_id).K();
    view.R = image.R();
    view.t = image.tvec;
    const PinholeCamera image_camera = view.ScaledTo(options.width, options.height);
    cv::Mat pixels(options.height, options.width, CV_8UC3, cv::Scalar(0, 0, 0));
    const MatFile image_depth = RenderPlaneDepth(image_camera, options.plane);
    for (int r = 0; r < options.height; ++r) {
      for (int c = 0; c < options.width; ++c) {
        const double d = image_depth.at(r, c);
        if (d > 0) pixels.at<cv::Vec3b>(r, c) = TextureColor(image_camera.BackprojectToWorld(c, r, d));
      }
    }
    const std::string image_path = dir + "/images/" + image.name;
    if (!cv::imwrite(image_path, pixels)) throw std::runtime_error(image_path + ": cannot write the test image");
    const PinholeCamera map_camera = view.ScaledTo(map_width, map_height);
    WriteMatFile(dir + "/stereo/depth_maps/" + image.name + ".photometric.bin",
                 RenderPlaneDepth(map_camera, options.plane));
  }
  return model;
}

}  // namespace testing
}  // namespace mvs
