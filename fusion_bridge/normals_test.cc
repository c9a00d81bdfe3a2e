// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/normals.h"

#include "colmap_plugin/formats/camera.h"
#include "fusion_bridge/testing/plane_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace mvs {
namespace {

PinholeCamera TestCamera(int width, int height, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  View view;
  view.width = 160;
  view.height = 120;
  view.K << 140, 0, 80, 0, 140, 60, 0, 0, 1;
  view.R = R;
  return view.ScaledTo(width, height);
}

Eigen::Vector3f NormalAt(const MatFile& normals, int r, int c) {
  return Eigen::Vector3f(normals.at(r, c, 0), normals.at(r, c, 1), normals.at(r, c, 2));
}

void ExpectPlaneNormals(const PinholeCamera& camera, const testing::Plane& plane) {
  const MatFile depth = testing::RenderPlaneDepth(camera, plane);
  const MatFile normals = ComputeNormalMap(depth, camera.K);
  ASSERT_EQ(normals.channels(), 3);
  ASSERT_EQ(normals.width(), depth.width());
  // The plane normal in the camera frame, oriented towards the camera (the origin).
  Eigen::Vector3d expected = camera.R * plane.normal;
  const Eigen::Vector3d point_on_plane =
      camera.BackprojectToCamera(camera.width / 2, camera.height / 2, depth.at(camera.height / 2, camera.width / 2));
  if (expected.dot(point_on_plane) > 0) expected = -expected;
  int checked = 0;
  for (int r = 0; r < depth.height(); ++r) {
    for (int c = 0; c < depth.width(); ++c) {
      ASSERT_GT(depth.at(r, c), 0.0f);
      const Eigen::Vector3d n = NormalAt(normals, r, c).cast<double>();
      ASSERT_NEAR(n.norm(), 1.0, 1e-5);
      ASSERT_NEAR((n - expected).norm(), 0.0, 1e-4) << "pixel " << c << "," << r;
      ASSERT_LT(n.dot(camera.BackprojectToCamera(c, r, depth.at(r, c))), 0.0);  // faces the camera
      ++checked;
    }
  }
  EXPECT_EQ(checked, depth.width() * depth.height());
}

TEST(ComputeNormalMap, TiltedPlaneMatchesTheAnalyticNormal) {
  testing::Plane plane;
  plane.normal = Eigen::Vector3d(0.3, -0.2, -1.0).normalized();
  plane.offset = -8.0;
  ExpectPlaneNormals(TestCamera(160, 120), plane);
}

TEST(ComputeNormalMap, RotatedCameraAndSmallerMap) {
  testing::Plane plane;
  plane.normal = Eigen::Vector3d(-0.2, 0.4, -1.0).normalized();
  plane.offset = -12.0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1.0, 0.1).normalized()).toRotationMatrix();
  ExpectPlaneNormals(TestCamera(40, 30, R), plane);  // a quarter-size map: K scaled
}

TEST(ComputeNormalMap, PlaneBehindTheNormalDirectionIsFlippedToFaceTheCamera) {
  testing::Plane plane;
  plane.normal = Eigen::Vector3d(0.1, 0.1, 1.0).normalized();  // points away from the camera
  plane.offset = 9.0;
  ExpectPlaneNormals(TestCamera(80, 60), plane);
}

TEST(ComputeNormalMap, DepthEdgesUseOneSidedDifferencesAndIsolatedPixelsGetZero) {
  const PinholeCamera camera = TestCamera(40, 30);
  MatFile depth(40, 30, 1, 5.0f);
  for (int r = 0; r < 30; ++r) {
    for (int c = 20; c < 40; ++c) depth.at(r, c) = 10.0f;  // a second fronto-parallel plane
  }
  depth.at(5, 5) = 0.0f;  // a hole
  for (int r = 10; r <= 12; ++r) {
    for (int c = 8; c <= 10; ++c) depth.at(r, c) = 0.0f;
  }
  depth.at(11, 9) = 7.0f;  // an isolated pixel inside a hole
  const MatFile normals = ComputeNormalMap(depth, camera.K);
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 40; ++c) {
      const Eigen::Vector3f n = NormalAt(normals, r, c);
      if (depth.at(r, c) <= 0.0f || (r == 11 && c == 9)) {
        EXPECT_EQ(n.norm(), 0.0f) << c << "," << r;
      } else {
        EXPECT_NEAR((n - Eigen::Vector3f(0, 0, -1)).norm(), 0.0f, 1e-5) << c << "," << r;
      }
    }
  }
}

// Median angle (degrees) between the normals of a noisy plane depth map and the true normal.
double MedianNormalErrorDeg(int window_radius, double noise, int window_step = 1) {
  const PinholeCamera camera = TestCamera(160, 120);
  testing::Plane plane;
  MatFile depth = testing::RenderPlaneDepth(camera, plane);
  std::mt19937 random(4);
  std::normal_distribution<float> gaussian(0.0f, static_cast<float>(noise));
  for (float& d : depth.data()) d *= 1.0f + gaussian(random);
  NormalMapOptions options;
  options.window_radius = window_radius;
  options.window_step = window_step;
  const MatFile normals = ComputeNormalMap(depth, camera.K, options);
  const Eigen::Vector3d truth = plane.normal;  // faces the camera at the origin already
  std::vector<double> errors;
  for (int r = 0; r < depth.height(); ++r) {
    for (int c = 0; c < depth.width(); ++c) {
      const double cosine = std::clamp(NormalAt(normals, r, c).cast<double>().dot(truth), -1.0, 1.0);
      errors.push_back(std::acos(cosine) * 180.0 / M_PI);
    }
  }
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  return errors[errors.size() / 2];
}

TEST(ComputeNormalMap, LargerWindowsAverageDepthNoise) {
  const double small = MedianNormalErrorDeg(1, 0.002);
  const double large = MedianNormalErrorDeg(3, 0.002);
  EXPECT_LT(large, small / 3.0) << "r = 1: " << small << " deg, r = 3: " << large << " deg";
  EXPECT_LT(large, 10.0);  // within fusion's default max_normal_error
  EXPECT_THROW(ComputeNormalMap(MatFile(4, 4, 1, 1.0f), Eigen::Matrix3d::Identity(), NormalMapOptions{0, 0.05}),
               std::runtime_error);
}

// A wide window sampled every second pixel averages the noise better than a dense narrow window of as many pixels
// and, for independent noise, about sqrt(289 / 81) = 1.9x worse than the dense wide window (a quarter of the cost).
TEST(ComputeNormalMap, SampledWideWindowsStillAverageDepthNoise) {
  const double dense_small = MedianNormalErrorDeg(3, 0.002);
  const double dense_wide = MedianNormalErrorDeg(8, 0.002);
  const double sampled_wide = MedianNormalErrorDeg(8, 0.002, 2);
  EXPECT_LT(sampled_wide, dense_small) << "r = 3: " << dense_small << " deg, r = 8 step 2: " << sampled_wide;
  EXPECT_LT(sampled_wide, 2.0 * dense_wide) << "r = 8: " << dense_wide << " deg, step 2: " << sampled_wide;
  NormalMapOptions options;
  options.window_step = 0;
  EXPECT_THROW(options.Check(), std::runtime_error);
  // A step beyond the radius samples the window's corners and centre: the radius, not an error.
  EXPECT_EQ(MedianNormalErrorDeg(2, 0.002, 5), MedianNormalErrorDeg(2, 0.002, 2));
}

TEST(MaskNormalMap, ZeroesNormalsOfInvalidDepth) {
  MatFile depth(4, 3, 1, 1.0f);
  depth.at(1, 2) = 0.0f;
  MatFile normals(4, 3, 3, 0.5f);
  MaskNormalMap(depth, &normals);
  EXPECT_EQ(normals.at(1, 2, 0), 0.0f);
  EXPECT_EQ(normals.at(1, 2, 2), 0.0f);
  EXPECT_EQ(normals.at(0, 0, 1), 0.5f);
  MatFile wrong(3, 3, 3);
  EXPECT_THROW(MaskNormalMap(depth, &wrong), std::runtime_error);
}

}  // namespace
}  // namespace mvs
