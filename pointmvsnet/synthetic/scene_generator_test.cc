// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/scene_generator.h"

#include "pointmvsnet/synthetic/renderer.h"

#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>

namespace mvs {
namespace {

std::vector<std::shared_ptr<const Texture>> NoiseTextures() {
  std::vector<std::shared_ptr<const Texture>> textures;
  for (int i = 0; i < 5; ++i) textures.push_back(MakeNoiseTexture("noise" + std::to_string(i), 128, 100 + i));
  return textures;
}

SceneOptions SmallOptions(const std::string& kind) {
  SceneOptions options;
  options.kind = kind;
  options.width = 96;
  options.height = 72;
  options.num_views = 4;
  options.supersampling = 2;
  return options;
}

bool SameMesh(const TriangleMesh& a, const TriangleMesh& b) {
  return a.vertices == b.vertices && a.faces == b.faces && a.uvs == b.uvs && a.face_materials == b.face_materials;
}

TEST(SceneOptionsTest, CheckRejectsBadValues) {
  SceneOptions options;
  EXPECT_NO_THROW(options.Check());
  auto expect_bad = [](SceneOptions bad) { EXPECT_THROW(bad.Check(), std::runtime_error); };
  SceneOptions o = options;
  o.kind = "castle";
  expect_bad(o);
  o = options;
  o.num_views = 0;
  expect_bad(o);
  o = options;
  o.width = 4;
  expect_bad(o);
  o = options;
  o.fov_deg = 180;
  expect_bad(o);
  o = options;
  o.texture_split = "holdout";
  expect_bad(o);
  o = options;
  o.kind = "room";
  o.trajectory = "ring";
  expect_bad(o);
  o = options;
  o.noise_sigma = -1;
  expect_bad(o);
}

TEST(GenerateSceneTest, SameSeedGivesIdenticalScenesAndImages) {
  const auto textures = NoiseTextures();
  SceneOptions options = SmallOptions("object_ring");
  options.noise_sigma = 3;  // noise is seeded too
  options.seed = 11;
  const Scene a = GenerateScene(options, textures);
  const Scene b = GenerateScene(options, textures);
  ASSERT_TRUE(SameMesh(a.mesh, b.mesh));
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    EXPECT_EQ(a.cameras[i].R, b.cameras[i].R);
    EXPECT_EQ(a.cameras[i].t, b.cameras[i].t);
    const RenderedView va = RenderView(a, a.cameras[i]);
    const RenderedView vb = RenderView(b, b.cameras[i]);
    EXPECT_EQ(cv::norm(va.image, vb.image, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(va.depth, vb.depth, cv::NORM_INF), 0.0);
  }
  options.seed = 12;
  const Scene c = GenerateScene(options, textures);
  EXPECT_FALSE(SameMesh(a.mesh, c.mesh));
}

TEST(GenerateSceneTest, ImagesDoNotDependOnTheNumberOfThreads) {
  SceneOptions options = SmallOptions("room");
  options.specular = 0.5;
  const Scene scene = GenerateScene(options, NoiseTextures());
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const RenderedView single = RenderView(scene, scene.cameras[2]);
  cv::setNumThreads(4);
  const RenderedView several = RenderView(scene, scene.cameras[2]);
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::norm(single.image, several.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(single.depth, several.depth, cv::NORM_INF), 0.0);
}

TEST(GenerateSceneTest, MoreViewsKeepTheGeometry) {
  const auto textures = NoiseTextures();
  SceneOptions options = SmallOptions("facade");
  const Scene a = GenerateScene(options, textures);
  options.num_views = 9;
  const Scene b = GenerateScene(options, textures);
  EXPECT_TRUE(SameMesh(a.mesh, b.mesh));
  EXPECT_EQ(b.cameras.size(), 9u);
}

TEST(GenerateSceneTest, EveryKindAndTrajectoryIsSeenByItsCameras) {
  const auto textures = NoiseTextures();
  std::vector<std::pair<std::string, std::string>> cases;
  for (const auto& kind : SceneKinds()) cases.emplace_back(kind, "auto");
  cases.emplace_back("object_ring", "hemisphere");
  cases.emplace_back("object_ring", "free");
  cases.emplace_back("room", "free");
  for (const auto& [kind, trajectory] : cases) {
    SceneOptions options = SmallOptions(kind);
    options.trajectory = trajectory;
    const Scene scene = GenerateScene(options, textures);
    EXPECT_GT(scene.mesh.NumFaces(), 200u) << kind;
    const Eigen::AlignedBox3d bounds = scene.mesh.Bounds();
    RenderOptions render;
    render.supersampling = 1;
    render.render_image = false;
    for (const auto& camera : scene.cameras) {
      const RenderedView view = RenderView(scene, camera, render);
      const double covered = cv::countNonZero(view.depth > 0) / static_cast<double>(view.depth.total());
      EXPECT_GT(covered, 0.4) << kind << " / " << trajectory << " camera " << camera.name;
      // Cameras are outside every surface: nothing nearer than a few centimetres.
      double min_depth = 0, max_depth = 0;
      cv::minMaxLoc(view.depth, &min_depth, &max_depth, nullptr, nullptr, view.depth > 0);
      EXPECT_GT(min_depth, 0.05) << kind << " camera " << camera.name;
      EXPECT_LT(max_depth, bounds.diagonal().norm()) << kind;
    }
  }
}

TEST(GenerateSceneTest, TerrainHasALargeDepthRange) {
  const Scene scene = GenerateScene(SmallOptions("terrain"), NoiseTextures());
  RenderOptions render;
  render.render_image = false;
  const RenderedView view = RenderView(scene, scene.cameras[1], render);
  double min_depth = 0, max_depth = 0;
  cv::minMaxLoc(view.depth, &min_depth, &max_depth, nullptr, nullptr, view.depth > 0);
  EXPECT_GT(max_depth / min_depth, 3.0);
}

TEST(GenerateSceneTest, UsesInstalledPhotosOfTheRequestedSplit) {
  SceneOptions options = SmallOptions("object_ring");
  options.texture_split = "validation";
  options.num_textures = 3;
  const Scene scene = GenerateScene(options);
  ASSERT_EQ(scene.textures.size(), 3u);
  for (const auto& texture : scene.textures) EXPECT_EQ(SplitOfTexture(texture->name), TextureSplit::kValidation);
}

}  // namespace
}  // namespace mvs
