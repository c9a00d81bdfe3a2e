// SPDX-License-Identifier: BSD-3-Clause
// End to end: render a small scene, run scripts/sparse_from_known_poses.sh (the real COLMAP binary) and check
// the triangulated points against the ground truth, which validates both pixel conventions (depth at
// integer coordinates, colour pixels centred at c + 0.5).
#include "pointmvsnet/synthetic/scene_folder.h"
#include "pointmvsnet/synthetic/scene_generator.h"
#include "pointmvsnet/synthetic/sparse_gt_check.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace mvs {
namespace {

namespace fs = std::filesystem;

TEST(SparseFromKnownPosesTest, TriangulatedPointsLieOnTheGroundTruth) {
  const fs::path root = fs::temp_directory_path() / ("mvs_sfm_test_" + std::to_string(::getpid()));
  fs::remove_all(root);
  SceneOptions options;
  options.num_views = 8;
  options.width = 320;
  options.height = 240;
  options.ring_arc_deg = 120;  // neighbours 17 degrees apart, like DTU's rows
  options.seed = 3;
  WriteSceneFolder(GenerateScene(options), (root / "scene").string());

  const std::string command = "SIFT_MAX_NUM_FEATURES=2048 bash '" + std::string(MVS_SOURCE_ROOT) +
                              "/scripts/sparse_from_known_poses.sh' '" + (root / "scene").string() + "' '" +
                              (root / "dense").string() + "' > '" + (root / "script.log").string() + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << "see " << (root / "script.log");
  ASSERT_TRUE(fs::exists(root / "dense" / "gt" / "depth_maps" / "000000.png.bin"));
  ASSERT_TRUE(fs::exists(root / "dense" / "images" / "000000.png"));

  const SparseModel model = ReadSparseModel((root / "dense" / "sparse").string());
  ASSERT_EQ(model.images.size(), 8u);
  const Camera& camera = model.cameras.begin()->second;
  EXPECT_EQ(camera.model, CameraModel::kPinhole);
  EXPECT_NEAR(camera.params[2], 160.0, 1e-9);  // intrinsics kept exactly

  const SparseGroundTruthReport report =
      CompareSparseWithGroundTruth(model, (root / "dense" / "gt" / "depth_maps").string());
  std::printf(
      "points %zu, median relative depth error %.4f%%, transfer error at 0 / -0.5 / +0.5: %.3f / %.3f / %.3f px\n",
      report.num_points, 100 * report.median_relative_depth_error, report.median_transfer_errors[0],
      report.median_transfer_errors[1], report.median_transfer_errors[2]);
  EXPECT_GT(report.num_points, 250u);  // about 600 with the Debian photos (8 views of 320x240)
  EXPECT_LT(report.median_relative_depth_error, 0.005);
  ASSERT_EQ(report.median_transfer_errors.size(), 3u);
  // Keypoints at their own coordinates transfer best; a half-pixel slip either way is clearly worse.
  EXPECT_LT(report.median_transfer_errors[0], 0.8 * report.median_transfer_errors[1]);
  EXPECT_LT(report.median_transfer_errors[0], 0.8 * report.median_transfer_errors[2]);
  if (!HasFailure()) fs::remove_all(root);  // kept for a look otherwise
}

}  // namespace
}  // namespace mvs
