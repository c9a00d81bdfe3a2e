// SPDX-License-Identifier: BSD-3-Clause
// The geometric_filter, fusion, evaluate_depth and evaluate_cloud commands, run in-process on an analytic
// workspace (a textured plane seen by four PINHOLE views, exact depth maps).
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/testing/run_command.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/ply.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "colmap_plugin/stereo/stereo_runner.h"
#include "fusion_bridge/subprocess.h"
#include "fusion_bridge/testing/plane_scene.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace mvs {
namespace {

namespace fs = std::filesystem;

class FusionCommandsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::PlaneSceneOptions scene;
    scene.num_views = 4;
    scene.map_width = 80;
    scene.map_height = 60;
    testing::WritePlaneWorkspace(dir_.path(), scene);
    // Ground truth beside the workspace, in the renderer's layout (gt/depth_maps/<name>.bin).
    for (int i = 0; i < 4; ++i) {
      const std::string name = "view_" + std::to_string(i) + ".png";
      fs::create_directories(dir_ / "gt/depth_maps");
      fs::copy_file(dir_ / ("stereo/depth_maps/" + name + ".photometric.bin"),
                    dir_ / ("gt/depth_maps/" + name + ".bin"));
    }
  }
  TempDir dir_;
};

TEST_F(FusionCommandsTest, GeometricFilterWritesMapsAndFusionConfig) {
  EXPECT_EQ(RunCommand({"geometric_filter", "--help"}), 0);
  ASSERT_EQ(RunCommand({"geometric_filter", "--workspace_path", dir_.path(), "--GeometricFilter.min_num_consistent",
                        "2", "--PhotometricFilter.min_confidence", "0.2,0.1"}),
            0);
  for (int i = 0; i < 4; ++i) {
    const std::string name = "view_" + std::to_string(i) + ".png";
    EXPECT_TRUE(fs::exists(dir_ / ("stereo/depth_maps/" + name + ".geometric.bin"))) << name;
    EXPECT_TRUE(fs::exists(dir_ / ("stereo/normal_maps/" + name + ".geometric.bin"))) << name;
  }
  EXPECT_EQ(ReadFusionConfig(dir_ / "stereo/fusion.cfg").size(), 4u);
  EXPECT_THROW(RunCommand({"geometric_filter", "--workspace_path", dir_.path(),
                           "--GeometricFilter.max_reprojection_error", "0"}),
               std::runtime_error);
  EXPECT_THROW(
      RunCommand({"geometric_filter", "--workspace_path", dir_.path(), "--PhotometricFilter.min_confidence", "x"}),
      std::runtime_error);
}

// Maps for some views only (a stereo run over --image_names): filter and fusion say how many of patch-match.cfg's
// views have maps and exit 2 without writing, unless a partial result is asked for.
TEST_F(FusionCommandsTest, APartialWorkspaceIsRefusedUnlessAskedFor) {
  fs::remove(dir_ / "stereo/depth_maps/view_2.png.photometric.bin");
  fs::remove(dir_ / "stereo/fusion.cfg");
  for (const std::string command : {"geometric_filter", "fusion"}) {
    ::testing::internal::CaptureStdout();
    EXPECT_EQ(RunCommand({command, "--workspace_path", dir_.path()}), 2) << command;
    const std::string log = ::testing::internal::GetCapturedStdout();
    EXPECT_NE(log.find("3 of 4 views of " + dir_ / "stereo/patch-match.cfg" +
                       " have photometric depth maps; without: view_2.png"),
              std::string::npos)
        << log;
    EXPECT_FALSE(fs::exists(dir_ / "stereo/fusion.cfg")) << command;
    EXPECT_FALSE(fs::exists(dir_ / "stereo/depth_maps/view_0.png.geometric.bin")) << command;
  }
  ASSERT_EQ(RunCommand({"geometric_filter", "--workspace_path", dir_.path(), "--allow_partial", "1",
                        "--GeometricFilter.min_num_consistent", "1"}),
            0);
  EXPECT_EQ(ReadFusionConfig(dir_ / "stereo/fusion.cfg").size(), 3u);
}

// Unrefined maps (patch_match_stereo --PhotometricRefinement.keep_unrefined 1) are read as candidates by default where
// they exist; "none" turns that off.
TEST_F(FusionCommandsTest, GeometricFilterTakesTheUnrefinedDepthWhereTheSourcesAgree) {
  const fs::path maps = dir_ / "stereo/depth_maps";
  const MatFile truth = ReadMatFile(maps / "view_0.png.photometric.bin");
  WriteMatFile(maps / "view_0.png.unrefined.bin", truth);
  WriteMatFile(maps / "view_0.png.photometric.bin", MatFile(truth.width(), truth.height(), 1, 5.0f));
  const auto kept = [&]() {
    size_t n = 0;
    const MatFile geometric = ReadMatFile(maps / "view_0.png.geometric.bin");  // data() of a temporary would dangle
    for (float d : geometric.data()) n += d > 0;
    return n;
  };
  ASSERT_EQ(RunCommand({"geometric_filter", "--workspace_path", dir_.path()}), 0);
  const size_t with_choice = kept();
  ASSERT_EQ(
      RunCommand({"geometric_filter", "--workspace_path", dir_.path(), "--GeometricFilter.alternative_types", "none"}),
      0);
  const size_t without = kept();
  EXPECT_GT(with_choice, truth.data().size() / 2);
  EXPECT_LT(without, with_choice / 10);
  // A list: the same map as a later candidate ("sweep") is found under its own name.
  fs::rename(maps / "view_0.png.unrefined.bin", maps / "view_0.png.sweep.bin");
  ASSERT_EQ(RunCommand({"geometric_filter", "--workspace_path", dir_.path(), "--GeometricFilter.alternative_types",
                        "unrefined,sweep"}),
            0);
  EXPECT_EQ(kept(), with_choice);
  EXPECT_THROW(RunCommand({"geometric_filter", "--workspace_path", dir_.path(), "--GeometricFilter.alternative_types",
                           "unrefined,"}),
               std::exception);
  // A misspelt type would select no map and keep fewer depths with no word: refused.
  EXPECT_THROW(RunCommand({"geometric_filter", "--workspace_path", dir_.path(), "--GeometricFilter.alternative_types",
                           "sweep,sweep1,swep_2"}),
               std::exception);
  // The filter reads by default every candidate the stereo writes by default.
  EXPECT_EQ(1 + StereoOptions().extra_sweep_window_shares.size(), kDefaultNumSweepCandidates);
}

TEST_F(FusionCommandsTest, FusionThenEvaluation) {
  if (!RunSubprocess({"sh", "-c", "command -v colmap"}).Succeeded()) GTEST_SKIP() << "colmap is not on PATH";
  const std::string fused = dir_ / "out/fused.ply";
  ASSERT_EQ(RunCommand({"fusion", "--workspace_path", dir_.path(), "--output_path", fused,
                        "--StereoFusion.min_num_pixels", "2"}),
            0);
  const PlyData cloud = ReadPly(fused);
  EXPECT_GT(cloud.vertices.size(), 300u);

  EXPECT_EQ(RunCommand({"evaluate_depth", "--workspace_path", dir_.path(), "--gt_path", dir_ / "gt", "--input_type",
                        "geometric"}),
            0);
  EXPECT_THROW(
      RunCommand({"evaluate_depth", "--workspace_path", dir_.path(), "--gt_path", dir_ / "gt", "--input_type", "x"}),
      std::runtime_error);  // no view has such maps
  EXPECT_THROW(
      RunCommand({"evaluate_depth", "--workspace_path", dir_.path(), "--gt_path", dir_ / "gt", "--input_type", "../x"}),
      std::runtime_error);
  // Against itself as ground truth: every distance is 0.
  EXPECT_EQ(RunCommand({"evaluate_cloud", "--input_path", fused, "--gt_cloud_path", fused, "--threshold", "0.01"}), 0);
  EXPECT_THROW(RunCommand({"evaluate_cloud", "--input_path", fused, "--threshold", "0.01"}),
               std::invalid_argument);  // no ground truth
  EXPECT_THROW(RunCommand({"evaluate_cloud", "--input_path", fused, "--gt_mesh_path", fused, "--threshold", "0.01"}),
               std::runtime_error);  // a cloud has no faces
}

}  // namespace
}  // namespace mvs
