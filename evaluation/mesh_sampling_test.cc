// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/mesh_sampling.h"

#include <gtest/gtest.h>

namespace mvs {
namespace {

// The unit square z = 0 as two triangles of unequal shape, and a small far triangle of area 0.005.
PlyData SquareMesh() {
  PlyData mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {5, 5, 5}, {5.1f, 5, 5}, {5, 5.1f, 5}};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}};
  return mesh;
}

TEST(SampleMeshSurface, UniformOverTheArea) {
  const PlyData mesh = SquareMesh();
  EXPECT_NEAR(MeshSurfaceArea(mesh), 1.005, 1e-6);
  MeshSamplingOptions options;
  options.point_spacing = 0.01;  // 10^4 samples per unit area
  const std::vector<Eigen::Vector3f> samples = SampleMeshSurface(mesh, options);
  EXPECT_NEAR(static_cast<double>(samples.size()), 10050.0, 3.0);  // stochastic rounding: +-1 per triangle
  std::vector<int> cells(100, 0);
  int far = 0;
  for (const Eigen::Vector3f& s : samples) {
    if (s.z() > 1.0f) {
      ++far;
      EXPECT_GE(s.x(), 5.0f - 1e-5f);
      EXPECT_LE(s.x() + s.y(), 10.1f + 1e-4f);
      continue;
    }
    ASSERT_EQ(s.z(), 0.0f);
    ASSERT_GE(s.x(), 0.0f);
    ASSERT_LE(s.x(), 1.0f);
    ASSERT_GE(s.y(), 0.0f);
    ASSERT_LE(s.y(), 1.0f);
    ++cells[std::min(9, static_cast<int>(s.x() * 10)) * 10 + std::min(9, static_cast<int>(s.y() * 10))];
  }
  EXPECT_NEAR(far, 50, 1);
  // 100 expected per 0.1 x 0.1 cell; Poisson spread is 10, so 55..145 holds for every cell.
  for (int count : cells) {
    EXPECT_GT(count, 55);
    EXPECT_LT(count, 145);
  }
  // Deterministic for a seed, different for another.
  EXPECT_EQ(SampleMeshSurface(mesh, options), samples);
  options.seed = 1;
  EXPECT_NE(SampleMeshSurface(mesh, options), samples);
}

TEST(SampleMeshSurface, ByCountAndBadInput) {
  MeshSamplingOptions options;
  options.num_samples = 2000;
  EXPECT_NEAR(static_cast<double>(SampleMeshSurface(SquareMesh(), options).size()), 2000.0, 3.0);
  PlyData no_faces;
  no_faces.vertices = {{0, 0, 0}};
  EXPECT_THROW(SampleMeshSurface(no_faces, options), std::runtime_error);
  options.num_samples = 0;
  EXPECT_THROW(SampleMeshSurface(SquareMesh(), options), std::runtime_error);
  options.point_spacing = 1e-5;
  options.max_samples = 1000;
  EXPECT_THROW(SampleMeshSurface(SquareMesh(), options), std::runtime_error);
}

}  // namespace
}  // namespace mvs
