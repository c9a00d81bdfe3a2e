// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/renderer.h"

#include "pointmvsnet/synthetic/scene_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace mvs {
namespace {

SceneCamera TestCamera(int width, int height, double focal) {
  SceneCamera camera;
  camera.name = "test.png";
  camera.width = width;
  camera.height = height;
  camera.K(0, 0) = camera.K(1, 1) = focal;
  camera.K(0, 2) = 0.5 * width;
  camera.K(1, 2) = 0.5 * height;
  return camera;  // at the origin, looking along +z
}

std::shared_ptr<const Texture> ConstantTexture(uint8_t value) {
  return MakeTexture("constant", cv::Mat(16, 16, CV_8UC3, cv::Scalar::all(value)));
}

// A scene with flat, fully ambient light so image values equal texture values.
Scene EmptyScene() {
  Scene scene;
  scene.textures = {ConstantTexture(0), ConstantTexture(255), MakeNoiseTexture("noise", 256, 7)};
  scene.materials = {Material{0}, Material{1}, Material{2}};
  scene.lighting.ambient = Eigen::Vector3f::Ones();
  scene.lighting.diffuse = Eigen::Vector3f::Zero();
  scene.background = Eigen::Vector3f::Zero();
  return scene;
}

RenderOptions Options(int supersampling) {
  RenderOptions options;
  options.supersampling = supersampling;
  return options;
}

TEST(RenderViewTest, FrontoParallelPlaneHasItsDistanceEverywhere) {
  Scene scene = EmptyScene();
  const double d = 2.5;
  // Finely tessellated, so shared edges are everywhere: holes or double hits would show.
  scene.mesh.Append(MakeQuad({-4, -3, d}, {8, 0, 0}, {0, 6, 0}, 17, 13), 2);
  const RenderedView view = RenderView(scene, TestCamera(64, 48, 50), Options(2));
  for (int r = 0; r < 48; ++r) {
    for (int c = 0; c < 64; ++c) {
      ASSERT_NEAR(view.depth.at<float>(r, c), d, 1e-6 * d) << "pixel " << c << ", " << r;
      const cv::Vec3f n = view.normals.at<cv::Vec3f>(r, c);
      ASSERT_NEAR(n[2], -1.0, 1e-5);
    }
  }
}

TEST(RenderViewTest, TiltedPlaneDepthFollowsRaysThroughIntegerPixelCoordinates) {
  Scene scene = EmptyScene();
  // Plane n . X = h in camera coordinates, tilted in both directions.
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const double h = 3.0;
  const Eigen::Vector3d u = n.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d v = n.cross(u);
  scene.mesh.Append(MakeQuad(h * n - 6 * u - 6 * v, 12 * u, 12 * v, 9, 9), 2);
  const SceneCamera camera = TestCamera(80, 60, 70);
  const RenderedView view = RenderView(scene, camera, Options(2));
  int checked = 0;
  for (int r = 0; r < 60; ++r) {
    for (int c = 0; c < 80; ++c) {
      const Eigen::Vector3d ray((c - camera.K(0, 2)) / camera.K(0, 0), (r - camera.K(1, 2)) / camera.K(1, 1), 1.0);
      const double expected = h / n.dot(ray);
      ASSERT_NEAR(view.depth.at<float>(r, c), expected, 2e-6 * expected) << "pixel " << c << ", " << r;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 80 * 60);
}

TEST(RenderViewTest, SphereDepthAtCentrePixel) {
  Scene scene = EmptyScene();
  const double distance = 5.0, radius = 1.25;
  // MakeSphere puts a pole vertex at centre - radius * z, on the ray through the principal point.
  scene.mesh.Append(MakeSphere({0, 0, distance}, radius, 32, 16), 2);
  const SceneCamera camera = TestCamera(64, 48, 60);
  const RenderedView view = RenderView(scene, camera, Options(1));
  EXPECT_NEAR(view.depth.at<float>(24, 32), distance - radius, 1e-5);
  EXPECT_EQ(view.depth.at<float>(0, 0), 0.0f);  // background
  // Silhouette: the sphere covers a disc of about f * r / sqrt(d^2 - r^2) pixels radius.
  const double expected_radius = 60 * radius / std::sqrt(distance * distance - radius * radius);
  EXPECT_GT(view.depth.at<float>(24, static_cast<int>(32 + expected_radius - 2)), 0.0f);
  EXPECT_EQ(view.depth.at<float>(24, static_cast<int>(32 + expected_radius + 2)), 0.0f);
}

TEST(RenderViewTest, ColourPixelCoversUnitSquareStartingAtItsIndex) {
  // Black for image x < 20.5, white beyond: pixel 20 spans [20, 21) so it is half grey; pixels 19 and 21 are pure.
  Scene scene = EmptyScene();
  const double z = 2.0, f = 40.0, cx = 16.0;
  const double edge_x = (20.5 - cx) / f * z;
  scene.mesh.Append(MakeQuad({-10, -10, z}, {10 + edge_x, 0, 0}, {0, 20, 0}), 0);
  scene.mesh.Append(MakeQuad({edge_x, -10, z}, {10 - edge_x, 0, 0}, {0, 20, 0}), 1);
  SceneCamera camera = TestCamera(32, 24, f);
  const RenderedView view = RenderView(scene, camera, Options(2));
  for (int r = 0; r < 24; ++r) {
    EXPECT_EQ(view.image.at<cv::Vec3b>(r, 19)[1], 0);
    EXPECT_NEAR(view.image.at<cv::Vec3b>(r, 20)[1], 128, 1);
    EXPECT_EQ(view.image.at<cv::Vec3b>(r, 21)[1], 255);
  }
}

TEST(RenderViewTest, NearestSurfaceWinsAndClippingKeepsGeometryBehindTheCameraOut) {
  Scene scene = EmptyScene();
  scene.mesh.Append(MakeQuad({-5, -5, 4}, {10, 0, 0}, {0, 10, 0}), 1);
  scene.mesh.Append(MakeQuad({-0.5, -0.5, 2}, {1, 0, 0}, {0, 1, 0}), 0);
  // A big quad crossing the camera plane (from z = -3 to z = 6) off to the side: must be clipped, not wrap.
  scene.mesh.Append(MakeQuad({3, -5, -3}, {0, 0, 9}, {0, 10, 0}), 1);
  const SceneCamera camera = TestCamera(64, 48, 40);
  const RenderedView view = RenderView(scene, camera, Options(1));
  EXPECT_NEAR(view.depth.at<float>(24, 32), 2.0, 1e-6);
  EXPECT_NEAR(view.depth.at<float>(2, 2), 4.0, 1e-5);
  // The side quad x = 3 is seen at column cx + f * 3 / z, so only nearer than the back plane from column 62 on.
  for (int r = 0; r < 48; ++r) {
    for (int c = 0; c < 64; ++c) {
      const float d = view.depth.at<float>(r, c);
      ASSERT_GT(d, 0.0f);
      ASSERT_LE(d, 4.0f + 1e-4f);
      if (c >= 62) {
        EXPECT_NEAR(d, 120.0 / (c - 32), 1e-4);
      }
    }
  }
}

TEST(RenderViewTest, ViewsOfAGeneratedSceneAgreeWhereBothSeeTheSurface) {
  SceneOptions options;
  options.width = 160;
  options.height = 120;
  options.num_views = 6;
  std::vector<std::shared_ptr<const Texture>> textures;
  for (int i = 0; i < 4; ++i) textures.push_back(MakeNoiseTexture("noise" + std::to_string(i), 128, i));
  const Scene scene = GenerateScene(options, textures);
  RenderOptions render = Options(1);
  render.render_image = false;
  std::vector<RenderedView> views;
  for (const auto& camera : scene.cameras) views.push_back(RenderView(scene, camera, render));
  int compared = 0, agreeing = 0, see_through = 0, occluded = 0;
  std::vector<double> errors;
  for (size_t i = 0; i < views.size(); ++i) {
    const size_t j = (i + 1) % views.size();
    const SceneCamera& a = scene.cameras[i];
    const SceneCamera& b = scene.cameras[j];
    for (int r = 0; r < a.height; r += 2) {
      for (int c = 0; c < a.width; c += 2) {
        const float d = views[i].depth.at<float>(r, c);
        if (d <= 0) continue;
        // Unproject pixel (c, r) of view i (integer coordinates) and project into view j.
        const Eigen::Vector3d x_cam =
            d * Eigen::Vector3d((c - a.K(0, 2)) / a.K(0, 0), (r - a.K(1, 2)) / a.K(1, 1), 1.0);
        const Eigen::Vector3d x_world = a.R.transpose() * (x_cam - a.t);
        const Eigen::Vector3d y = b.R * x_world + b.t;
        if (y.z() <= 0) continue;
        const double u = b.K(0, 0) * y.x() / y.z() + b.K(0, 2), v = b.K(1, 1) * y.y() / y.z() + b.K(1, 2);
        const int c0 = static_cast<int>(std::floor(u)), r0 = static_cast<int>(std::floor(v));
        if (c0 < 0 || r0 < 0 || c0 + 1 >= b.width || r0 + 1 >= b.height) continue;
        const cv::Mat& depth = views[j].depth;
        const double d00 = depth.at<float>(r0, c0), d01 = depth.at<float>(r0, c0 + 1);
        const double d10 = depth.at<float>(r0 + 1, c0), d11 = depth.at<float>(r0 + 1, c0 + 1);
        const double lo = std::min({d00, d01, d10, d11}), hi = std::max({d00, d01, d10, d11});
        if (lo <= 0 || hi > 1.01 * lo) continue;  // depth edge in view j
        // 1/z is affine in image coordinates on a plane, so bilinear interpolation of 1/z is exact there.
        const double fu = u - c0, fv = v - r0;
        const double interpolated = 1.0 / ((1 - fv) * ((1 - fu) / d00 + fu / d01) + fv * ((1 - fu) / d10 + fu / d11));
        if (interpolated < y.z() * (1 - 1e-3)) {
          ++occluded;  // something in front of the point in view j
          continue;
        }
        ++compared;
        const double error = std::abs(interpolated - y.z()) / y.z();
        errors.push_back(error);
        // Exact on planes; across a crease (sphere facets, box edges) interpolation is off by up to ~0.5%.
        if (error < 2e-3) ++agreeing;
        if (interpolated > y.z() * 1.01) ++see_through;  // view j sees past a surface view i sees: a hole
      }
    }
  }
  ASSERT_GT(compared, 2000);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 2e-6);
  EXPECT_GT(agreeing, 0.98 * compared) << agreeing << " of " << compared << ", occluded " << occluded;
  EXPECT_LT(see_through, 0.005 * compared) << see_through << " of " << compared;
}

TEST(RenderViewTest, RejectsBadInput) {
  Scene scene = EmptyScene();
  scene.mesh.Append(MakeQuad({-1, -1, 2}, {2, 0, 0}, {0, 2, 0}), 5);  // material 5 does not exist
  EXPECT_THROW(RenderView(scene, TestCamera(32, 24, 30), Options(1)), std::runtime_error);
  Scene ok = EmptyScene();
  EXPECT_THROW(RenderView(ok, TestCamera(0, 24, 30), Options(1)), std::runtime_error);
  EXPECT_THROW(RenderView(ok, TestCamera(32, 24, 30), Options(0)), std::runtime_error);
}

}  // namespace
}  // namespace mvs
