// SPDX-License-Identifier: BSD-3-Clause
// Real scenes from two-view sample folders: shared frames merge samples into one multi-view scene, sources are
// chosen by what they see, intrinsics follow the scaling, and bad folders are named in the error.
#include "pointmvsnet/training/real_scenes.h"

#include "colmap_plugin/formats/sparse_model.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "pointmvsnet/training/testing/real_sample_folder.h"
#include "pointmvsnet/training/training_data.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

namespace mvs {
namespace {

// Three views of a rendered facade (a reference and two sources) with exact ground truth.
const TrainingSample& Rendered() {
  static const TrainingSample sample = RenderedFacadeSample(128, 96, 3, 5, /*supersampling=*/1);
  return sample;
}

// A sample folder of views `a` and `b`, deepest reference pixel at 10 m; `turn_deg` turns view b's pose.
void WriteSample(const std::string& dir, int a, int b, double turn_deg = 0, bool write_scale = false) {
  RealSampleFolderOptions options;
  options.turn_deg = turn_deg;
  options.write_scale = write_scale;
  if (write_scale) options.png_step = 0.01;
  WriteRealSampleFolder(dir, Rendered(), a, b, options);
}

TEST(RealScenes, SamplesSharingAFrameMergeIntoOneScene) {
  TempDir dir;
  WriteSample(dir / "pair_a", 0, 1);
  WriteSample(dir / "pair_b", 1, 2);  // view 1 again, the same bytes
  const std::vector<RealScene> merged = ReadRealScenes(dir.path());
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].name, "pair_a+pair_b");
  ASSERT_EQ(merged[0].frames.size(), 3u);
  EXPECT_EQ(merged[0].frames[2].sample, "pair_b");

  RealSceneReadOptions separate;
  separate.merge_shared_frames = false;
  const std::vector<RealScene> pairs = ReadRealScenes(dir.path(), separate);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[1].frames.size(), 2u);

  // Every frame of the merged scene has a source; scenes of fewer frames than asked are skipped.
  RealSampleOptions options;
  options.min_source_overlap = 0.05;
  EXPECT_EQ(ListRealViews(merged, options, 3).size(), 3u);
  EXPECT_TRUE(ListRealViews(pairs, options, 3).empty());
}

TEST(RealScenes, SampleHasScaledCamerasTruthAndRangedSources) {
  TempDir dir;
  WriteSample(dir / "pair_a", 0, 1);
  WriteSample(dir / "pair_b", 1, 2, 0, /*write_scale=*/false);
  const std::vector<RealScene> scenes = ReadRealScenes(dir.path());
  RealSampleOptions options;
  options.max_image_size = 64;  // 128x96 -> 64x48
  options.min_source_overlap = 0.05;
  RealSourceChoice choice;
  const TrainingSample sample = LoadRealSample(scenes[0], 0, options, &choice);
  ASSERT_EQ(sample.reference.image.cols, 64);
  ASSERT_EQ(sample.reference.image.rows, 48);
  EXPECT_NEAR(sample.reference.K(0, 0), 0.5 * Rendered().reference.K(0, 0), 1e-9);
  EXPECT_NEAR(sample.reference.K(1, 2), 0.5 * Rendered().reference.K(1, 2), 1e-9);
  ASSERT_EQ(sample.sources.size(), choice.frames.size());
  ASSERT_FALSE(choice.frames.empty());
  for (size_t s = 1; s < choice.overlaps.size(); ++s) EXPECT_GE(choice.overlaps[s - 1], choice.overlaps[s]);
  EXPECT_EQ(sample.source_depths.size(), sample.sources.size());
  // Depth in metres at the sample's size, by the maps' nearest resampler: label pixel (c, r) is frame pixel
  // (2c + 1, 2r + 1), whose area holds its centre; the range brackets it as COLMAP's stretch does.
  ASSERT_EQ(sample.depth.size(), cv::Size(64, 48));
  const cv::Mat full = ReadRealFrameDepth(scenes[0].frames[0]);
  ASSERT_EQ(full.size(), cv::Size(128, 96));
  for (int r = 0; r < 48; ++r)
    for (int c = 0; c < 64; ++c) ASSERT_EQ(sample.depth.at<float>(r, c), full.at<float>(2 * r + 1, 2 * c + 1));
  double lo = 0, hi = 0;
  cv::minMaxLoc(sample.depth, nullptr, &hi);
  EXPECT_NEAR(hi, 10.0, 0.05);
  cv::minMaxLoc(sample.depth, &lo, nullptr, nullptr, nullptr, sample.depth > 0);
  EXPECT_LT(sample.depth_min, lo);
  EXPECT_GT(sample.depth_max, hi);
  // The cameras agree with the truth: a reference point lands in a source at the source's own depth.
  const int r = 24, c = 32;
  const double d = sample.depth.at<float>(r, c);
  ASSERT_GT(d, 0);
  const InputView& ref = sample.reference;
  const Eigen::Vector3d X = ref.R.transpose() * (d * (ref.K.inverse() * Eigen::Vector3d(c, r, 1)) - ref.t);
  const InputView& src = sample.sources[0];
  const Eigen::Vector3d x = src.K * (src.R * X + src.t);
  const int sc = static_cast<int>(std::lround(x.x() / x.z())), sr = static_cast<int>(std::lround(x.y() / x.z()));
  ASSERT_TRUE(sc >= 0 && sr >= 0 && sc < 64 && sr < 48);
  EXPECT_NEAR(sample.source_depths[0].at<float>(sr, sc), (src.R * X + src.t).z(), 0.03 * d);

  // Only a seen source counts: asking for more overlap than any frame has leaves the view without sources.
  options.min_source_overlap = 1.0;
  EXPECT_TRUE(LoadRealSample(scenes[0], 0, options).sources.empty());
  EXPECT_THROW(LoadRealSample(scenes[0], 3, options), std::invalid_argument);
}

TEST(RealScenes, DepthScaleFileAndManifestFlags) {
  TempDir dir;
  WriteSample(dir / "kept", 0, 1, 0, /*write_scale=*/true);
  WriteSample(dir / "flagged", 1, 2);
  std::ofstream(dir / "manifest.tsv") << "index\tname\tflag\n0\tkept\t-\n1\tflagged\tgt_inconsistent\n";
  const std::vector<RealScene> scenes = ReadRealScenes(dir.path());
  ASSERT_EQ(scenes.size(), 1u);
  EXPECT_EQ(scenes[0].name, "kept");
  EXPECT_DOUBLE_EQ(scenes[0].frames[0].depth_scale, 0.01);
  RealSampleOptions options;
  options.min_source_overlap = 0.05;
  const TrainingSample sample = LoadRealSample(scenes[0], 0, options);
  double hi = 0;
  cv::minMaxLoc(sample.depth, nullptr, &hi);
  EXPECT_NEAR(hi, 10.0, 0.02);  // 1 cm steps read back in metres
}

// A mis-registered frame, chained through another: its pose is registered back to the truth, frame 0 stays.
TEST(RealScenes, SceneFramesAreRegisteredToEachOther) {
  // Registration needs texture at a few pixels' scale: a larger rendering than the other tests'.
  const TrainingSample sample = RenderedFacadeSample(320, 240, 3, 5);
  RealSampleFolderOptions turn;
  turn.turn_deg = 1.0;
  TempDir truth, turned;
  WriteRealSampleFolder(truth / "pair_a", sample, 0, 1);
  WriteRealSampleFolder(truth / "pair_b", sample, 1, 2);
  WriteRealSampleFolder(turned / "pair_a", sample, 0, 1);
  WriteRealSampleFolder(turned / "pair_b", sample, 1, 2, turn);
  const RealScene reference = ReadRealScenes(truth.path()).at(0);
  RealScene scene = ReadRealScenes(turned.path()).at(0);
  ASSERT_EQ(scene.frames.size(), 3u);
  auto angle_deg = [](const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a * b.transpose()).angle() * 180 / M_PI;
  };
  ASSERT_NEAR(angle_deg(scene.frames[2].R, reference.frames[2].R), 1.0, 1e-6);
  RealSampleOptions options;
  options.min_source_overlap = 0.05;
  const std::vector<RealFrameRegistration> registrations = RegisterSceneFrames(&scene, options);
  ASSERT_EQ(registrations.size(), 2u);
  for (const RealFrameRegistration& registration : registrations) EXPECT_NE(registration.frame, 0);
  EXPECT_EQ(scene.frames[0].R, reference.frames[0].R);
  EXPECT_EQ(scene.frames[0].t, reference.frames[0].t);
  EXPECT_LT(angle_deg(scene.frames[2].R, reference.frames[2].R), 0.1);
  EXPECT_LT(angle_deg(scene.frames[1].R, reference.frames[1].R), 0.1);
}

TEST(RealScenes, BadFoldersAreNamed) {
  TempDir dir;
  EXPECT_THROW(ReadRealScenes(dir / "missing"), std::runtime_error);
  try {
    ReadRealScenes(dir.path());
    ADD_FAILURE() << "an empty folder was read";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("no sample folders"), std::string::npos) << error.what();
  }
  WriteSample(dir / "pair_a", 0, 1);
  WriteSample(dir / "pair_b", 1, 2);
  // The shared frame with another pose in pair_b: not one world frame.
  {
    TempDir other;
    WriteSample(other / "pair_a", 0, 1);
    WriteSample(other / "pair_b", 2, 1, 5.0);
    try {
      ReadRealScenes(other.path());
      ADD_FAILURE() << "disagreeing poses were merged";
    } catch (const std::runtime_error& error) {
      EXPECT_NE(std::string(error.what()).find("different poses"), std::string::npos) << error.what();
    }
  }
  std::filesystem::remove(dir / "pair_b/gt_depth/0001.png");
  try {
    ReadRealScenes(dir.path());
    ADD_FAILURE() << "a missing depth map was not noticed";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("pair_b/gt_depth/0001.png"), std::string::npos) << error.what();
  }
}

// The shipped validation set, when this machine has it: its shared frames give multi-view scenes.
TEST(RealScenes, TumPairsGiveMultiViewScenes) {
  const std::string root = std::string(MVS_SOURCE_ROOT) + "/../shared/data/tum-rgbd-pairs";
  if (!std::filesystem::exists(root + "/manifest.tsv")) GTEST_SKIP() << root << " is not on this machine";
  const std::vector<RealScene> scenes = ReadRealScenes(root);
  int multi_view = 0, frames = 0;
  for (const RealScene& scene : scenes)
    if (scene.frames.size() >= 3) {
      ++multi_view;
      frames += static_cast<int>(scene.frames.size());
    }
  // manifest.tsv's shares_a_frame_with links 35 pairs into 13 sequences.
  EXPECT_EQ(multi_view, 13);
  EXPECT_GE(frames, 40);
}

}  // namespace
}  // namespace mvs
