// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/colmap_fusion.h"

#include "colmap_plugin/formats/ply.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "fusion_bridge/geometric_filter.h"
#include "fusion_bridge/subprocess.h"
#include "fusion_bridge/testing/plane_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace mvs {
namespace {

namespace fs = std::filesystem;

bool ColmapOnPath() { return RunSubprocess({"sh", "-c", "command -v colmap"}).Succeeded(); }

// A few 160x120 views of a textured plane with exact depth maps, filtered and listed in fusion.cfg.
void PrepareWorkspace(const std::string& dir, int map_width, int map_height) {
  testing::PlaneSceneOptions scene;
  scene.num_views = 4;
  scene.map_width = map_width;
  scene.map_height = map_height;
  testing::WritePlaneWorkspace(dir, scene);
  const Workspace workspace(dir);
  GeometricFilterOptions filter;
  filter.verbose = false;
  GeometricFilter(workspace, filter);
  EXPECT_EQ(WriteWorkspaceFusionConfig(workspace, "geometric").size(), 4u);
}

StereoFusionOptions FusionOptions(const std::string& dir) {
  StereoFusionOptions options;
  options.workspace_path = dir;
  options.output_path = dir + "/out/fused.ply";  // a folder that does not exist yet
  options.min_num_pixels = 2;
  options.num_threads = 2;
  return options;
}

class ColmapFusionTest : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    if (!ColmapOnPath()) GTEST_SKIP() << "colmap is not on PATH";
  }
};

// COLMAP fuses our maps into points on the plane, also from maps smaller than the images (it scales K).
TEST_P(ColmapFusionTest, FusesPointsOnThePlane) {
  const int scale = GetParam();
  TempDir dir;
  PrepareWorkspace(dir.path(), 160 / scale, 120 / scale);
  const StereoFusionResult result = RunColmapStereoFusion(FusionOptions(dir.path()));
  EXPECT_GT(result.num_points, 1000u / (scale * scale)) << result.log;
  const PlyData cloud = ReadPly(dir.path() + "/out/fused.ply");
  ASSERT_EQ(cloud.vertices.size(), result.num_points);
  ASSERT_EQ(cloud.normals.size(), result.num_points);
  ASSERT_EQ(cloud.colors.size(), result.num_points);
  const testing::Plane plane;
  std::vector<double> distances;
  for (size_t i = 0; i < cloud.vertices.size(); ++i) {
    distances.push_back(std::abs(plane.SignedDistance(cloud.vertices[i].cast<double>())));
    // Fused normals are the map normals averaged: the plane's, up to sign.
    EXPECT_NEAR(std::abs(cloud.normals[i].cast<double>().dot(plane.normal)), 1.0, 1e-3);
  }
  // COLMAP takes the per-coordinate median of a cluster, which leaves a tilted plane by a little (median
  // 3e-4 at depth 10 here); half a pixel of convention error would put the points ~1e-2 off it.
  std::sort(distances.begin(), distances.end());
  EXPECT_LT(distances[distances.size() / 2], 1.5e-3) << "pixel convention or K scaling is wrong";
  EXPECT_LT(distances.back(), 3e-2);
}

INSTANTIATE_TEST_SUITE_P(MapScales, ColmapFusionTest, ::testing::Values(1, 2));

TEST(ColmapFusion, MissingNormalMapReportsColmapsError) {
  if (!ColmapOnPath()) GTEST_SKIP() << "colmap is not on PATH";
  TempDir dir;
  PrepareWorkspace(dir.path(), 80, 60);
  fs::remove(dir.path() + "/stereo/normal_maps/view_2.png.geometric.bin");
  try {
    RunColmapStereoFusion(FusionOptions(dir.path()));
    FAIL() << "expected COLMAP to fail";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("colmap stereo_fusion failed"), std::string::npos) << message;
    EXPECT_NE(message.find("view_2.png.geometric.bin"), std::string::npos) << message;  // COLMAP's own text
  }
}

TEST(ColmapFusion, UnknownFusionConfigNameReportsColmapsError) {
  if (!ColmapOnPath()) GTEST_SKIP() << "colmap is not on PATH";
  TempDir dir;
  PrepareWorkspace(dir.path(), 80, 60);
  const Workspace workspace(dir.path());
  EXPECT_THROW(WriteWorkspaceFusionConfig(workspace, "geometric", {"view_0.png", "nope.png"}), std::runtime_error);
  WriteFusionConfig(workspace.FusionConfigPath(), {"view_0.png", "nope.png"});
  try {
    RunColmapStereoFusion(FusionOptions(dir.path()));
    FAIL() << "expected COLMAP to fail";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("COLMAP's output"), std::string::npos) << message;
    EXPECT_NE(message.find("nope.png"), std::string::npos) << message;
  }
}

TEST(ColmapFusion, ChecksOptionsAndInputsBeforeRunning) {
  StereoFusionOptions options;
  options.workspace_path = "/nonexistent/ws";
  options.output_path = "/tmp/x.ply";
  options.input_type = "geometricc";
  EXPECT_THROW(options.Check(), std::runtime_error);
  options.input_type = "geometric";
  try {
    RunColmapStereoFusion(options);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ws"), std::string::npos) << e.what();
  }
  TempDir dir;
  options.workspace_path = dir.path();
  EXPECT_THROW(RunColmapStereoFusion(options), std::runtime_error);  // no stereo/fusion.cfg
  const std::vector<std::string> command = StereoFusionCommand(FusionOptions("/w"));
  const auto at = std::find(command.begin(), command.end(), "--StereoFusion.min_num_pixels");
  ASSERT_NE(at, command.end());
  EXPECT_EQ(*(at + 1), "2");
}

TEST(ColmapFusion, MissingColmapIsAClearError) {
  TempDir dir;
  PrepareWorkspace(dir.path(), 40, 30);
  StereoFusionOptions options = FusionOptions(dir.path());
  options.colmap_path = "/nonexistent/bin/colmap";
  try {
    RunColmapStereoFusion(options);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/bin/colmap"), std::string::npos) << e.what();
  }
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A failed fusion (COLMAP missing, not COLMAP, or COLMAP failing on the maps) leaves the previous cloud and its
// .vis byte for byte, and no partial file; a successful one replaces both.
TEST(ColmapFusion, FailedFusionKeepsThePreviousCloud) {
  if (!ColmapOnPath()) GTEST_SKIP() << "colmap is not on PATH";
  TempDir dir;
  PrepareWorkspace(dir.path(), 80, 60);
  StereoFusionOptions options = FusionOptions(dir.path());
  RunColmapStereoFusion(options);
  const std::string cloud = ReadBytes(options.output_path);
  const std::string vis = ReadBytes(options.output_path + ".vis");
  ASSERT_FALSE(cloud.empty());
  ASSERT_FALSE(vis.empty());
  for (const std::string colmap : {"/nonexistent/bin/colmap", "/bin/false", "/bin/true"}) {
    options.colmap_path = colmap;
    EXPECT_THROW(RunColmapStereoFusion(options), std::runtime_error) << colmap;
    EXPECT_EQ(ReadBytes(options.output_path), cloud) << colmap;
    EXPECT_EQ(ReadBytes(options.output_path + ".vis"), vis) << colmap;
  }
  options.colmap_path = "colmap";
  fs::remove(dir.path() + "/stereo/normal_maps/view_2.png.geometric.bin");  // COLMAP itself fails
  EXPECT_THROW(RunColmapStereoFusion(options), std::runtime_error);
  EXPECT_EQ(ReadBytes(options.output_path), cloud);
  EXPECT_EQ(ReadBytes(options.output_path + ".vis"), vis);
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(options.output_path).parent_path())) {
    ++files;
    EXPECT_EQ(entry.path().string().find(".partial-"), std::string::npos) << entry.path();
  }
  EXPECT_EQ(files, 2u);
}

TEST(ColmapFusion, CheckColmapRunsNamesTheExecutable) {
  if (ColmapOnPath()) EXPECT_NO_THROW(CheckColmapRuns("colmap"));
  for (const std::string colmap : {"/nonexistent/bin/colmap", "/bin/false", "/bin/true"}) {
    try {
      CheckColmapRuns(colmap);
      ADD_FAILURE() << colmap << ": no error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("--colmap_path " + colmap), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace mvs
