// SPDX-License-Identifier: BSD-3-Clause
// The export_real_scene command: two real-layout pairs that share a frame become one scene folder of three distinct
// images with their known poses, metric ground-truth depth that import_depth_maps takes, and a positive extent.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/testing/run_command.h"
#include "colmap_plugin/formats/key_value_file.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/sparse_model.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "colmap_plugin/formats/workspace.h"
#include "colmap_plugin/stereo/import_depth_maps.h"
#include "pointmvsnet/training/testing/real_sample_folder.h"
#include "pointmvsnet/training/training_data.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace mvs {
namespace {

namespace fs = std::filesystem;

const Image& ImageNamed(const SparseModel& model, const std::string& name) {
  for (const auto& [id, image] : model.images)
    if (image.name == name) return image;
  throw std::runtime_error("no image " + name);
}

class ExportRealSceneTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const TrainingSample sample = RenderedFacadeSample(96, 64, 3, 11);
    // Not millimetres, so that a reader assuming TUM's scale would fail the depth check.
    RealSampleFolderOptions folder;
    folder.write_scale = true;
    folder.png_step = 0.0005;
    WriteRealSampleFolder(root_ + "/rgbd_000", sample, 0, 1, folder);
    WriteRealSampleFolder(root_ + "/rgbd_001", sample, 1, 2, folder);  // frame 1 again: one scene of three frames
  }
  TempDir dir_;
  const std::string root_ = dir_ / "pairs";
  const std::string out_ = dir_ / "scene";
};

TEST_F(ExportRealSceneTest, WritesTheMergedSceneInTheRenderedSceneLayout) {
  ASSERT_EQ(RunCommand({"export_real_scene", "--input_path", root_, "--output_path", out_, "--RealScene.index", "0"}),
            0);
  // The shared frame once: rgbd_001/0000.png is rgbd_000/0001.png.
  const std::vector<std::pair<std::string, std::string>> expected = {{"rgbd_000_0000.png", "rgbd_000/0000"},
                                                                     {"rgbd_000_0001.png", "rgbd_000/0001"},
                                                                     {"rgbd_001_0001.png", "rgbd_001/0001"}};
  std::set<std::string> written;
  for (const auto& entry : fs::directory_iterator(out_ + "/images")) written.insert(entry.path().filename().string());
  EXPECT_EQ(written, (std::set<std::string>{"rgbd_000_0000.png", "rgbd_000_0001.png", "rgbd_001_0001.png"}));

  const SparseModel model = ReadSparseModelText(out_ + "/sparse");
  ASSERT_EQ(model.cameras.size(), 1u);
  EXPECT_TRUE(model.cameras.begin()->second.IsPinhole());
  ASSERT_EQ(model.images.size(), 3u);
  EXPECT_TRUE(model.points3D.empty());
  for (const auto& [name, source] : expected) {
    const std::string sample = root_ + "/" + fs::path(source).parent_path().string();
    const std::string stem = fs::path(source).filename().string();
    EXPECT_EQ(ReadFileBytes(out_ + "/images/" + name), ReadFileBytes(sample + "/images/" + stem + ".png")) << name;
    // The pose the sample's own model gives that image.
    const Image& known = ImageNamed(ReadSparseModelText(sample + "/sparse"), stem + ".png");
    const Image& exported = ImageNamed(model, name);
    EXPECT_LT((exported.R() - known.R()).norm(), 1e-9) << name;
    EXPECT_LT((exported.tvec - known.tvec).norm(), 1e-9) << name;

    // Depth in metres: PNG units times the sample's scale.txt step.
    const MatFile depth = ReadMatFile(out_ + "/gt/depth_maps/" + name + ".bin", 1);
    const cv::Mat png = cv::imread(sample + "/gt_depth/" + stem + ".png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(depth.width(), png.cols);
    ASSERT_EQ(depth.height(), png.rows);
    int valid = 0;
    for (int r = 0; r < png.rows; ++r)
      for (int c = 0; c < png.cols; ++c) {
        const float metres = static_cast<float>(png.at<uint16_t>(r, c) * 0.0005);
        ASSERT_FLOAT_EQ(depth.at(r, c), metres) << name << " at " << c << "," << r;
        valid += png.at<uint16_t>(r, c) > 0;
      }
    EXPECT_GT(valid, png.rows * png.cols / 2) << name;
  }
  const double extent = KeyValueFileNumber(out_ + "/gt/scene_info.txt", "extent");
  EXPECT_GT(extent, 0.1);
  EXPECT_LT(extent, 100.0);  // the deepest reference pixel is at 10 m
  EXPECT_EQ(KeyValueFileNumber(out_ + "/gt/scene_info.txt", "num_views"), 3);

  // The folder is a workspace whose images import_depth_maps finds in gt/depth_maps (the names match).
  EXPECT_EQ(ImportDepthMaps(Workspace(out_, /*check_images=*/false), out_ + "/gt/depth_maps", /*overwrite=*/true,
                            NormalMapOptions{}),
            3);
  for (const auto& [name, source] : expected)
    EXPECT_TRUE(fs::exists(out_ + "/stereo/depth_maps/" + name + ".photometric.bin")) << name;
}

TEST_F(ExportRealSceneTest, ListsScenesAndRejectsABadIndex) {
  ::testing::internal::CaptureStdout();
  ASSERT_EQ(RunCommand({"export_real_scene", "--input_path", root_, "--RealScene.list", "1"}), 0);
  const std::string listing = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(listing.find("\n0 rgbd_000+rgbd_001 3\n"), std::string::npos) << listing;
  EXPECT_FALSE(fs::exists(out_));

  try {
    RunCommand({"export_real_scene", "--input_path", root_, "--output_path", out_, "--RealScene.index", "1"});
    ADD_FAILURE() << "index 1 of one scene was accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("--RealScene.index 1 is out of range"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("has 1 scenes"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(fs::exists(out_ + "/images"));
  // Neither an index nor the list: nothing to do is an error, not a silent success.
  EXPECT_THROW(RunCommand({"export_real_scene", "--input_path", root_}), std::invalid_argument);
  // A pair alone is no multi-view scene.
  fs::remove_all(root_ + "/rgbd_001");
  EXPECT_THROW(
      RunCommand({"export_real_scene", "--input_path", root_, "--output_path", out_, "--RealScene.index", "0"}),
      std::runtime_error);
}

}  // namespace
}  // namespace mvs
