// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/research/real_scene_export.h"

#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/sparse_model.h"
#include "colmap_plugin/formats/workspace.h"
#include "pointmvsnet/synthetic/scene_folder.h"
#include "pointmvsnet/training/depth_accuracy.h"
#include "pointmvsnet/training/real_scenes.h"

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mvs {
namespace {

namespace fs = std::filesystem;

// "<sample>_<image file name>", with anything but [A-Za-z0-9._+-] as '_': sparse_from_known_poses.sh rewrites
// images.txt with awk, which splits names at spaces.
std::string ExportedImageName(const RealFrame& frame) {
  std::string name = frame.sample + "_" + fs::path(frame.image_path).filename().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '+' && c != '-') c = '_';
  }
  return name;
}

// Scenes with at least `min_frames` frames, in ReadRealScenes order: what --RealScene.index counts.
std::vector<RealScene> MultiViewScenes(const std::string& root, int min_frames) {
  std::vector<RealScene> scenes = ReadRealScenes(root);
  const auto too_small = [&](const RealScene& scene) { return static_cast<int>(scene.frames.size()) < min_frames; };
  scenes.erase(std::remove_if(scenes.begin(), scenes.end(), too_small), scenes.end());
  return scenes;
}

void ExportScene(const RealScene& scene, const std::string& root, int index, const std::string& output_path,
                 const std::string& poses_note) {
  const RealFrame& first = scene.frames.at(0);
  // sparse_from_known_poses.sh takes one PINHOLE camera for all images.
  for (const RealFrame& frame : scene.frames) {
    if (frame.width != first.width || frame.height != first.height || !frame.K.isApprox(first.K, 1e-12)) {
      throw std::runtime_error(frame.image_path + ": its camera differs from that of " + first.image_path +
                               " (export_real_scene writes one PINHOLE camera per scene)");
    }
  }
  std::vector<std::string> names;
  for (const RealFrame& frame : scene.frames) names.push_back(ExportedImageName(frame));
  if (std::set<std::string>(names.begin(), names.end()).size() != names.size()) {
    throw std::runtime_error(root + ": scene " + scene.name + " gives two images the same exported name");
  }
  // Stale images from another scene would make the SfM script fail later ("database image has no known pose").
  const fs::path images_dir = fs::path(output_path) / "images";
  if (fs::is_directory(images_dir)) {
    for (const auto& entry : fs::directory_iterator(images_dir)) {
      const std::string name = entry.path().filename().string();
      if (std::find(names.begin(), names.end(), name) == names.end()) {
        throw std::runtime_error(entry.path().string() + ": not an image of scene " + scene.name +
                                 "; write the scene to an empty folder");
      }
    }
  }

  SparseModel model;
  model.cameras[1] =
      Camera::Pinhole(1, first.width, first.height, first.K(0, 0), first.K(1, 1), first.K(0, 2), first.K(1, 2));
  Eigen::AlignedBox3d bounds;
  double depth_min = std::numeric_limits<double>::infinity(), depth_max = 0;
  size_t num_points = 0;
  for (size_t i = 0; i < scene.frames.size(); ++i) {
    const RealFrame& frame = scene.frames[i];
    const cv::Mat image = cv::imread(frame.image_path, cv::IMREAD_COLOR);
    if (image.empty()) throw std::runtime_error(frame.image_path + ": cannot decode the image");
    if (image.cols != frame.width || image.rows != frame.height) {
      throw std::runtime_error(frame.image_path + ": image is " + std::to_string(image.cols) + "x" +
                               std::to_string(image.rows) + " but its camera is " + std::to_string(frame.width) + "x" +
                               std::to_string(frame.height));
    }
    const cv::Mat depth = ReadRealFrameDepth(frame);  // metres
    WriteFileAtomically((images_dir / names[i]).string(), ReadFileContents(frame.image_path));
    WriteMatFile((fs::path(output_path) / "gt/depth_maps" / (names[i] + ".bin")).string(), DepthMatToMatFile(depth));

    Image registered;
    registered.image_id = static_cast<uint32_t>(i + 1);
    registered.camera_id = 1;
    registered.name = names[i];
    registered.SetPose(frame.R, frame.t);
    model.images[registered.image_id] = registered;

    // World points of the ground truth, X = R^T (d K^-1 [c, r, 1] - t): their bounding box gives the extent.
    const Eigen::Matrix3d K_inverse = frame.K.inverse();
    for (int row = 0; row < depth.rows; ++row) {
      const float* d = depth.ptr<float>(row);
      for (int col = 0; col < depth.cols; ++col) {
        if (!(d[col] > 0)) continue;
        const Eigen::Vector3d camera_point = d[col] * (K_inverse * Eigen::Vector3d(col, row, 1.0));
        bounds.extend(frame.R.transpose() * (camera_point - frame.t));
        depth_min = std::min(depth_min, static_cast<double>(d[col]));
        depth_max = std::max(depth_max, static_cast<double>(d[col]));
        ++num_points;
      }
    }
  }
  if (num_points == 0) throw std::runtime_error(root + ": scene " + scene.name + " has no valid ground-truth depth");
  WriteSparseModelText(model, (fs::path(output_path) / "sparse").string());

  std::ostringstream info;
  info.precision(9);
  info << "# Real scene with sensor ground truth (colmap_pointmvsnet_research export_real_scene)\n";
  info << "kind real\n";
  info << "source " << root << "\n";
  info << "scene " << scene.name << "\n";
  info << "index " << index << "\n";
  info << "num_views " << scene.frames.size() << "\n";
  info << "poses " << poses_note << "\n";
  info << "width " << first.width << "\nheight " << first.height << "\n";
  info << "bbox_min " << Vector3Text(bounds.min()) << "\n";
  info << "bbox_max " << Vector3Text(bounds.max()) << "\n";
  info << "extent " << bounds.diagonal().norm() << "\n";
  info << "depth_min " << depth_min << "\n";
  info << "depth_max " << depth_max << "\n";
  info << "num_gt_points " << num_points << "\n";
  WriteFileAtomically((fs::path(output_path) / "gt/scene_info.txt").string(), info.str());
}

}  // namespace

void RealSceneExportOptions::Check() const {
  const RealSceneExportOptions& o = *this;
  if (o.min_frames < 2) throw std::invalid_argument("export_real_scene: --RealScene.min_frames must be >= 2");
  if (o.index < -1) throw std::invalid_argument("export_real_scene: --RealScene.index must be >= 0 (or -1: none)");
  if (!o.list && o.index < 0) {
    throw std::invalid_argument("export_real_scene: give --RealScene.index N or --RealScene.list 1");
  }
  if (o.index >= 0 && o.output_path.empty()) throw std::invalid_argument("export_real_scene: --output_path is empty");
}

int CountRealScenes(const std::string& input_path, int min_frames) {
  return static_cast<int>(MultiViewScenes(input_path, min_frames).size());
}

void RunRealSceneExport(const RealSceneExportOptions& o) {
  o.Check();
  const std::vector<RealScene> scenes = MultiViewScenes(o.input_path, o.min_frames);
  if (o.list) {
    std::cout << "# index name frames (scenes of " << o.input_path << " with at least " << o.min_frames << " frames)\n";
    for (size_t i = 0; i < scenes.size(); ++i)
      std::cout << i << " " << scenes[i].name << " " << scenes[i].frames.size() << "\n";
    std::cout << std::flush;
  }
  if (o.index < 0) return;
  if (o.index >= static_cast<int>(scenes.size())) {
    const std::string indices =
        scenes.empty() ? std::string() : " (indices 0 to " + std::to_string(scenes.size() - 1) + ")";
    throw std::runtime_error("export_real_scene: --RealScene.index " + std::to_string(o.index) +
                             " is out of range: " + o.input_path + " has " + std::to_string(scenes.size()) +
                             " scenes of at least " + std::to_string(o.min_frames) + " frames" + indices);
  }
  RealScene scene = scenes[o.index];
  std::cout << "Exporting scene " << o.index << " (" << scene.name << ", " << scene.frames.size() << " frames)"
            << std::endl;
  std::string registration_note = "as given";
  if (o.register_poses) {
    const std::vector<RealFrameRegistration> registrations = RegisterSceneFrames(&scene, RealSampleOptions());
    for (const RealFrameRegistration& r : registrations) {
      std::printf(
          "Registered frame %d through frame %d (overlap %.0f %%): pose moved %.2f deg and %.1f mm, median "
          "residual %.1f -> %.1f grey levels\n",
          r.frame, r.through, 100 * r.overlap, r.result.rotation_change_deg, 1000 * r.result.translation_change,
          r.result.initial_residual, r.result.final_residual);
    }
    std::fflush(stdout);
    registration_note = "registered " + std::to_string(registrations.size()) + " of " +
                        std::to_string(scene.frames.size() - 1) + " frames to frame 0";
  }
  ExportScene(scene, o.input_path, o.index, o.output_path, registration_note);
  std::cout << "Wrote " << o.output_path << std::endl;
}

}  // namespace mvs
