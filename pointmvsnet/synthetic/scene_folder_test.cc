// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/scene_folder.h"

#include "colmap_plugin/formats/mat_file.h"
#include "pointmvsnet/synthetic/scene_generator.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace mvs {
namespace {

namespace fs = std::filesystem;

std::string ReadBytes(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream bytes;
  bytes << file.rdbuf();
  return bytes.str();
}

class SceneFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("mvs_scene_folder_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    options_.width = 80;
    options_.height = 60;
    options_.num_views = 3;
    options_.supersampling = 2;
    options_.seed = 5;
    for (int i = 0; i < 3; ++i) textures_.push_back(MakeNoiseTexture("noise" + std::to_string(i), 128, i));
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_;
  SceneOptions options_;
  std::vector<std::shared_ptr<const Texture>> textures_;
};

TEST_F(SceneFolderTest, WritesImagesGroundTruthAndAModelThatReadsBack) {
  const Scene scene = GenerateScene(options_, textures_);
  int progress_calls = 0;
  const SceneFolderSummary summary =
      WriteSceneFolder(scene, (root_ / "a").string(), [&](int, int count, const SceneCamera&, double) {
        ++progress_calls;
        EXPECT_EQ(count, 3);
      });
  EXPECT_EQ(progress_calls, 3);
  EXPECT_GT(summary.depth_min, 0.0);
  EXPECT_GT(summary.depth_max, summary.depth_min);

  const SparseModel model = ReadSparseModel((root_ / "a" / "sparse").string());
  ASSERT_EQ(model.images.size(), 3u);
  ASSERT_EQ(model.cameras.size(), 1u);
  const Camera& camera = model.cameras.at(1);
  EXPECT_EQ(camera.model, CameraModel::kPinhole);
  EXPECT_EQ(camera.width, 80u);
  EXPECT_NEAR(camera.params[0], scene.cameras[0].K(0, 0), 1e-9);
  EXPECT_NEAR(camera.params[2], 40.0, 1e-12);
  EXPECT_TRUE(model.points3D.empty());
  for (uint32_t id = 1; id <= 3; ++id) {
    const Image& image = model.images.at(id);
    const SceneCamera& truth = scene.cameras[id - 1];
    EXPECT_EQ(image.name, truth.name);
    EXPECT_LT((image.R() - truth.R).norm(), 1e-9);
    EXPECT_LT((image.tvec - truth.t).norm(), 1e-9);
    EXPECT_TRUE(fs::exists(root_ / "a" / "images" / image.name));
    const MatFile depth = ReadMatFile((root_ / "a" / "gt" / "depth_maps" / (image.name + ".bin")).string(), 1);
    const RenderedView view = RenderView(scene, truth);
    ASSERT_EQ(depth.width(), 80);
    for (int r = 0; r < 60; ++r) {
      for (int c = 0; c < 80; ++c) ASSERT_EQ(depth.at(r, c), view.depth.at<float>(r, c));
    }
    const MatFile normals = ReadMatFile((root_ / "a" / "gt" / "normal_maps" / (image.name + ".bin")).string(), 3);
    EXPECT_EQ(normals.width(), 80);
  }
  const std::string ply = ReadBytes(root_ / "a" / "gt" / "mesh.ply");
  const std::string vertex_line = "element vertex " + std::to_string(scene.mesh.vertices.size()) + "\n";
  const std::string face_line = "element face " + std::to_string(scene.mesh.faces.size()) + "\n";
  EXPECT_NE(ply.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(ply.find(vertex_line), std::string::npos);
  const size_t header_end = ply.find("end_header\n") + 11;
  EXPECT_EQ(ply.size() - header_end, scene.mesh.vertices.size() * 12 + scene.mesh.faces.size() * 13);
  const std::string info = ReadBytes(root_ / "a" / "gt" / "scene_info.txt");
  EXPECT_NE(info.find("kind object_ring\n"), std::string::npos);
  EXPECT_NE(info.find("seed 5\n"), std::string::npos);
  EXPECT_NE(info.find("depth_max "), std::string::npos);
}

TEST_F(SceneFolderTest, SameSeedWritesIdenticalBytes) {
  WriteSceneFolder(GenerateScene(options_, textures_), (root_ / "a").string());
  WriteSceneFolder(GenerateScene(options_, textures_), (root_ / "b").string());
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root_ / "a")) {
    if (!entry.is_regular_file()) continue;
    const fs::path relative = fs::relative(entry.path(), root_ / "a");
    EXPECT_EQ(ReadBytes(entry.path()), ReadBytes(root_ / "b" / relative)) << relative;
    ++files;
  }
  EXPECT_EQ(files, 3 * 3 + 3 + 2);  // images, depth, normals; sparse; mesh, info
}

}  // namespace
}  // namespace mvs
