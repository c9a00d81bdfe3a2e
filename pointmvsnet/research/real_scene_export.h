// SPDX-License-Identifier: BSD-3-Clause
// What `colmap_pointmvsnet_research export_real_scene` runs: one real multi-view scene (two-view samples that share
// frames, merged by real_scenes.h) written as a scene folder in render_scene's layout
// (pointmvsnet/synthetic/scene_folder.h), so that scripts/sparse_from_known_poses.sh, import_depth_maps and the
// fused-cloud comparison run on real photographs:
//   images/<sample>_<image name>     the images, byte copies (names unique across the merged samples)
//   sparse/{cameras,images,points3D}.txt   one PINHOLE camera, the known poses, no points
//   gt/depth_maps/<name>.bin         ground-truth depth in metres, COLMAP matrix format, 0 = invalid
//   gt/scene_info.txt                source, scene name, views, bounding box and extent of the ground truth
#pragma once

#include <string>

namespace mvs {

struct RealSceneExportOptions {
  std::string input_path;   // folder of two-view samples (<name>/{images,gt_depth,sparse}, e.g. tum-rgbd-pairs)
  std::string output_path;  // scene folder to write
  int index = -1;           // the N-th scene (from 0) with at least min_frames frames; -1: none
  bool list = false;        // print one line per such scene: index, name, frames
  int min_frames = 3;
  bool register_poses = false;  // register the frames' poses to each other through their ground truth first
  void Check() const;           // throws std::invalid_argument "export_real_scene: ..."
};

// Checks `options`, lists the scenes when asked, then writes the chosen one (progress on stdout); throws naming the
// file on a bad input.
void RunRealSceneExport(const RealSceneExportOptions& options);

// How many scenes of at least `min_frames` frames the samples under `input_path` merge into (the indices 0 .. n-1).
int CountRealScenes(const std::string& input_path, int min_frames);

}  // namespace mvs
