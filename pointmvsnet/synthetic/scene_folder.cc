// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/scene_folder.h"

#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/workspace.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace mvs {

namespace {

MatFile ToMatFile(const cv::Mat& map) {
  const int channels = map.channels();
  MatFile mat(map.cols, map.rows, channels);
  for (int row = 0; row < map.rows; ++row) {
    const float* p = map.ptr<float>(row);
    for (int col = 0; col < map.cols; ++col) {
      for (int c = 0; c < channels; ++c) mat.at(row, col, c) = p[col * channels + c];
    }
  }
  return mat;
}

}  // namespace

std::string Vector3Text(const Eigen::Vector3d& v) {
  std::ostringstream text;
  text.precision(9);
  text << v.x() << " " << v.y() << " " << v.z();
  return text.str();
}

SparseModel SceneSparseModel(const Scene& scene) {
  SparseModel model;
  for (size_t i = 0; i < scene.cameras.size(); ++i) {
    const SceneCamera& view = scene.cameras[i];
    uint32_t camera_id = 0;
    for (const auto& [id, camera] : model.cameras) {
      if (camera.width == static_cast<uint64_t>(view.width) && camera.height == static_cast<uint64_t>(view.height) &&
          camera.params == std::vector<double>{view.K(0, 0), view.K(1, 1), view.K(0, 2), view.K(1, 2)}) {
        camera_id = id;
      }
    }
    if (camera_id == 0) {
      const Camera camera = Camera::Pinhole(static_cast<uint32_t>(model.cameras.size() + 1), view.width, view.height,
                                            view.K(0, 0), view.K(1, 1), view.K(0, 2), view.K(1, 2));
      camera_id = camera.camera_id;
      model.cameras[camera_id] = camera;
    }
    Image image;
    image.image_id = static_cast<uint32_t>(i + 1);
    image.camera_id = camera_id;
    image.name = view.name;
    image.SetPose(view.R, view.t);
    model.images[image.image_id] = image;
  }
  return model;
}

SceneFolderSummary WriteSceneFolder(const Scene& scene, const std::string& path, const SceneProgress& progress) {
  if (path.empty()) throw std::runtime_error("WriteSceneFolder: empty output path");
  SceneFolderSummary summary;
  double depth_min = std::numeric_limits<double>::infinity(), depth_max = 0;
  const int count = static_cast<int>(scene.cameras.size());
  for (int i = 0; i < count; ++i) {
    const SceneCamera& camera = scene.cameras[i];
    const auto start = std::chrono::steady_clock::now();
    const RenderedView view = RenderView(scene, camera);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    summary.render_seconds += seconds;
    std::vector<uint8_t> png;
    if (!cv::imencode(".png", view.image, png)) throw std::runtime_error("cannot encode image " + camera.name);
    WriteFileAtomically(path + "/images/" + camera.name, std::string(png.begin(), png.end()));
    WriteMatFile(path + "/gt/depth_maps/" + camera.name + ".bin", ToMatFile(view.depth));
    WriteMatFile(path + "/gt/normal_maps/" + camera.name + ".bin", ToMatFile(view.normals));
    for (int row = 0; row < view.depth.rows; ++row) {
      const float* d = view.depth.ptr<float>(row);
      for (int col = 0; col < view.depth.cols; ++col) {
        if (d[col] > 0) {
          depth_min = std::min(depth_min, static_cast<double>(d[col]));
          depth_max = std::max(depth_max, static_cast<double>(d[col]));
        }
      }
    }
    if (progress) progress(i, count, camera, seconds);
  }
  summary.depth_min = depth_max > 0 ? depth_min : 0;
  summary.depth_max = depth_max;
  WriteSparseModelText(SceneSparseModel(scene), path + "/sparse");
  WriteMeshPly(scene.mesh, path + "/gt/mesh.ply");

  const Eigen::AlignedBox3d bounds = scene.mesh.Bounds();
  std::ostringstream info;
  info.precision(9);
  info << "# Synthetic scene with exact ground truth (colmap_pointmvsnet_research render_scene)\n";
  info << "kind " << scene.options.kind << "\n";
  info << "seed " << scene.options.seed << "\n";
  info << "trajectory " << scene.options.trajectory << "\n";
  info << "num_views " << count << "\n";
  info << "width " << scene.options.width << "\nheight " << scene.options.height << "\n";
  info << "fov_deg " << scene.options.fov_deg << "\n";
  info << "bbox_min " << Vector3Text(bounds.min()) << "\n";
  info << "bbox_max " << Vector3Text(bounds.max()) << "\n";
  info << "extent " << bounds.diagonal().norm() << "\n";
  info << "depth_min " << summary.depth_min << "\n";
  info << "depth_max " << summary.depth_max << "\n";
  info << "num_vertices " << scene.mesh.vertices.size() << "\nnum_triangles " << scene.mesh.faces.size() << "\n";
  info << "texture_split " << scene.options.texture_split << "\n";
  info << "textures";
  for (const auto& texture : scene.textures) info << " " << texture->name;
  info << "\n";
  info << "supersampling " << scene.options.supersampling << "\n";
  info << "exposure_variation " << scene.options.exposure_variation << "\nspecular " << scene.options.specular << "\n";
  info << "noise_sigma " << scene.options.noise_sigma << "\nblur_sigma " << scene.options.blur_sigma << "\n";
  WriteFileAtomically(path + "/gt/scene_info.txt", info.str());
  return summary;
}

}  // namespace mvs
