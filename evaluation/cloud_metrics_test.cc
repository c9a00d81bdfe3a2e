// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/cloud_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mvs {
namespace {

std::vector<Eigen::Vector3f> Grid(int n, float spacing, float z = 0.0f) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) points.emplace_back(i * spacing, j * spacing, z);
  }
  return points;
}

TEST(EvaluatePointCloud, ShiftedCloudGivesTheShift) {
  const std::vector<Eigen::Vector3f> gt = Grid(20, 1.0f);
  const std::vector<Eigen::Vector3f> shifted = Grid(20, 1.0f, 0.05f);
  const CloudMetrics close = EvaluatePointCloud(shifted, gt, 0.1);
  EXPECT_NEAR(close.accuracy_mean, 0.05, 1e-6);
  EXPECT_NEAR(close.accuracy_median, 0.05, 1e-6);
  EXPECT_NEAR(close.completeness_mean, 0.05, 1e-6);
  EXPECT_NEAR(close.completeness_median, 0.05, 1e-6);
  EXPECT_DOUBLE_EQ(close.precision, 1.0);
  EXPECT_DOUBLE_EQ(close.recall, 1.0);
  EXPECT_DOUBLE_EQ(close.fscore, 1.0);
  const CloudMetrics strict = EvaluatePointCloud(shifted, gt, 0.03);
  EXPECT_DOUBLE_EQ(strict.precision, 0.0);
  EXPECT_DOUBLE_EQ(strict.fscore, 0.0);
}

TEST(EvaluatePointCloud, FScoreOfAKnownCase) {
  // Ground truth: a 10 x 10 grid of spacing 1. Reconstruction: half of it exactly, plus 25 points far away.
  const std::vector<Eigen::Vector3f> gt = Grid(10, 1.0f);
  std::vector<Eigen::Vector3f> points(gt.begin(), gt.begin() + 50);
  for (int k = 0; k < 25; ++k) points.emplace_back(k % 10, k / 10, 10.0f);  // 10 above a grid point
  const CloudMetrics m = EvaluatePointCloud(points, gt, 0.5);
  EXPECT_EQ(m.num_points, 75u);
  EXPECT_EQ(m.num_gt_points, 100u);
  EXPECT_NEAR(m.precision, 50.0 / 75.0, 1e-12);
  EXPECT_NEAR(m.recall, 0.5, 1e-12);  // the other half is >= 1 away
  EXPECT_NEAR(m.fscore, 4.0 / 7.0, 1e-12);
  EXPECT_NEAR(m.accuracy_median, 0.0, 1e-9);
  EXPECT_NEAR(m.accuracy_mean, 25 * 10.0 / 75.0, 1e-5);
}

TEST(EvaluatePointCloud, RejectsEmptyAndNonFiniteClouds) {
  const std::vector<Eigen::Vector3f> gt = Grid(3, 1.0f);
  EXPECT_THROW(EvaluatePointCloud({}, gt, 0.1), std::runtime_error);
  std::vector<Eigen::Vector3f> bad = gt;
  bad[1].x() = NAN;
  try {
    EvaluatePointCloud(bad, gt, 0.1);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("1 non-finite"), std::string::npos) << e.what();
  }
  EXPECT_THROW(EvaluatePointCloud(gt, gt, 0.0), std::runtime_error);
}

TEST(EvaluatePointCloudAgainstMesh, PointsAboveAPlaneMesh) {
  PlyData mesh;
  mesh.vertices = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}};
  // Points 0.02 above the middle of the square: accuracy exactly 0.02 (point-to-triangle), precision 1.
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) points.emplace_back(0.5f + i * 0.025f, 0.5f + j * 0.025f, 0.02f);
  }
  const CloudMetrics m = EvaluatePointCloudAgainstMesh(points, mesh, 0.05);
  EXPECT_NEAR(m.accuracy_median, 0.02, 1e-6);
  EXPECT_NEAR(m.accuracy_mean, 0.02, 1e-6);
  EXPECT_DOUBLE_EQ(m.precision, 1.0);
  // The reconstruction covers [0.5, 1.475]^2 of the 2 x 2 square: recall about a quarter of the area.
  EXPECT_NEAR(m.recall, (1.075 * 1.075) / 4.0, 0.03);
  EXPECT_NEAR(static_cast<double>(m.num_gt_points), 4.0 / (0.0125 * 0.0125), 3.0);  // spacing threshold / 4
}

}  // namespace
}  // namespace mvs
