// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/camera.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mvs {
namespace {

PinholeCamera TestCamera() {
  PinholeCamera camera;
  camera.width = 100;
  camera.height = 80;
  camera.K << 100, 0.5, 50, 0, 110, 40, 0, 0, 1;
  camera.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  camera.t = Eigen::Vector3d(0.1, -0.2, 0.4);
  return camera;
}

TEST(PinholeCamera, ProjectsWhatItBackprojects) {
  const PinholeCamera camera = TestCamera();
  const Eigen::Vector3d world = camera.BackprojectToWorld(12.25, 70.5, 3.5);
  const Eigen::Vector3d pixel = camera.ProjectWorld(world);
  EXPECT_NEAR(pixel.x(), 12.25, 1e-9);
  EXPECT_NEAR(pixel.y(), 70.5, 1e-9);
  EXPECT_NEAR(pixel.z(), 3.5, 1e-12);
  // P is K [R | t], the centre is where t vanishes.
  const Eigen::Vector3d projected = camera.P() * world.homogeneous();
  EXPECT_NEAR(projected.x() / projected.z(), 12.25, 1e-9);
  EXPECT_NEAR((camera.R * camera.Center() + camera.t).norm(), 0.0, 1e-12);
}

TEST(PinholeCamera, ScalesAsColmapDoesWithoutAHalfPixelShift) {
  const PinholeCamera camera = TestCamera();
  const PinholeCamera half = camera.ScaledTo(50, 40);
  EXPECT_EQ(half.width, 50);
  EXPECT_EQ(half.height, 40);
  EXPECT_EQ(half.R, camera.R);
  EXPECT_EQ(half.t, camera.t);
  // Map pixel (c, r) is image coordinate (2c, 2r): a world point's map coordinates are half its image ones.
  const Eigen::Vector3d world = camera.BackprojectToWorld(31, 17, 2.0);
  const Eigen::Vector3d in_map = half.ProjectWorld(world);
  EXPECT_NEAR(in_map.x(), 15.5, 1e-9);
  EXPECT_NEAR(in_map.y(), 8.5, 1e-9);
  EXPECT_EQ(half.K, ScaleIntrinsics(camera.K, 100, 80, 50, 40));
  EXPECT_DOUBLE_EQ(half.K(0, 2), 25.0);  // not (50 + 0.5) / 2 - 0.5
  EXPECT_THROW(camera.ScaledTo(0, 40), std::runtime_error);
  EXPECT_THROW(ScaleIntrinsics(camera.K, 100, -1, 50, 40), std::runtime_error);
}

TEST(Resampling, KeepsPixelAreasAligned) {
  // Halving: new pixel c covers source pixels 2c and 2c + 1, its centre between them.
  EXPECT_DOUBLE_EQ(SourceCoordinate(0, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(SourceCoordinate(3, 2.0), 6.5);
  // Doubling: new pixels 2c and 2c + 1 straddle source pixel c.
  EXPECT_DOUBLE_EQ(SourceCoordinate(4, 0.5), 1.75);
  EXPECT_DOUBLE_EQ(SourceCoordinate(5, 0.5), 2.25);
  // The nearest source pixel is the one whose area holds the new pixel's centre, clamped to the source.
  EXPECT_EQ(NearestSourcePixel(0, 4, 8), 0);
  EXPECT_EQ(NearestSourcePixel(1, 4, 8), 0);
  EXPECT_EQ(NearestSourcePixel(2, 4, 8), 1);
  EXPECT_EQ(NearestSourcePixel(7, 4, 8), 3);
  EXPECT_EQ(NearestSourcePixel(0, 8, 4), 1);
  EXPECT_EQ(NearestSourcePixel(3, 8, 4), 7);
  EXPECT_EQ(NearestSourcePixel(2, 5, 3), 4);  // (2.5) * 5 / 3 = 4.17
  for (int size : {3, 7, 64}) {
    for (int source : {1, 5, 64, 101}) {
      for (int c = 0; c < size; ++c) {
        const int nearest = NearestSourcePixel(c, source, size);
        EXPECT_GE(nearest, 0);
        EXPECT_LT(nearest, source);
        // Within half a source pixel of the aligned coordinate (clamped at the borders).
        const double coordinate = SourceCoordinate(c, static_cast<double>(source) / size);
        EXPECT_LE(std::abs(nearest - std::clamp(coordinate, 0.0, source - 1.0)), 0.5 + 1e-12);
      }
    }
  }
}

}  // namespace
}  // namespace mvs
