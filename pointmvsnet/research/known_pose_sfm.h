// SPDX-License-Identifier: BSD-3-Clause
// Sparse points the way users get them, for a scene whose cameras are known (a rendered scene, an exported real
// one, the Middlebury ring): COLMAP's SIFT features (CPU) with the known PINHOLE intrinsics, exhaustive matching,
// point_triangulator on the known poses (poses and intrinsics held fixed), then image_undistorter into a COLMAP
// dense workspace, with the scene's gt/ copied beside it. What `triangulate_known_poses` (and
// scripts/sparse_from_known_poses.sh) runs; every COLMAP step is the real binary, through fusion_bridge/subprocess.h.
#pragma once

#include "colmap_plugin/formats/sparse_model.h"

#include <cstdint>
#include <map>
#include <string>

namespace mvs {

struct KnownPoseSfmOptions {
  // images/ and sparse/{cameras,images}.txt: one PINHOLE camera, the known world-to-camera poses (no points needed).
  std::string scene_path;
  // The dense workspace to write (images/, sparse/, stereo/, and gt/ when the scene has one); sfm/ inside keeps
  // COLMAP's database, the models and a log per step.
  std::string output_path;
  std::string colmap_path = "colmap";
  std::string sqlite_path = "sqlite3";  // reads the image ids COLMAP gave (point_triangulator matches by id)
  int num_threads = -1;                 // COLMAP's: -1 = all cores
  int sift_max_num_features = 8192;     // COLMAP's default; fewer makes exhaustive matching much faster

  // Throws std::invalid_argument naming the option or the scene's file that is wrong.
  void Check() const;
};

struct KnownPoseSfmReport {
  size_t num_images = 0;
  size_t num_points = 0;
  size_t num_observations = 0;
  double mean_reprojection_error = 0;  // pixels, over the points (as COLMAP's model_analyzer)
  double seconds = 0;
};

// Runs every step, printing each as it starts and ends; throws std::runtime_error with the end of the failed step's
// log (and its path), or when the triangulation gives no point.
KnownPoseSfmReport TriangulateKnownPoses(const KnownPoseSfmOptions& options);

// The known model with the ids COLMAP's database gave its images and its one camera: poses and intrinsics as they
// are, no 2D or 3D points. Throws std::runtime_error naming an image the database lacks, or one it has without a
// known pose.
SparseModel KnownPosesWithDatabaseIds(const SparseModel& known, const std::map<std::string, uint32_t>& database_images,
                                      uint32_t database_camera_id);

// "id|name" lines (sqlite3's output of SELECT image_id, name FROM images) -> name -> id; throws naming `source` and
// the line that is not of that form.
std::map<std::string, uint32_t> ParseDatabaseImages(const std::string& text, const std::string& source);

}  // namespace mvs
