// SPDX-License-Identifier: BSD-3-Clause
// Dense, uniform samples of a triangle mesh's surface (ground truth for point-cloud evaluation).
#pragma once

#include "colmap_plugin/formats/ply.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace mvs {

struct MeshSamplingOptions {
  // Samples per unit area = 1 / point_spacing^2 (so neighbouring samples lie about point_spacing apart).
  double point_spacing = 0.0;
  // Alternatively the total number of samples (used when point_spacing is 0).
  size_t num_samples = 0;
  uint32_t seed = 0;
  size_t max_samples = 50'000'000;  // beyond this is an error (the spacing is too fine for the mesh)

  void Check() const;
};

// Area-uniform random samples: each triangle gets area * density samples (stochastically rounded, so small
// triangles keep the density), placed uniformly inside it. Deterministic for a seed. Throws for a mesh without
// faces or area.
// `triangle_of_sample`, when given, receives the face index of each sample.
std::vector<Eigen::Vector3f> SampleMeshSurface(const PlyData& mesh, const MeshSamplingOptions& options,
                                               std::vector<int>* triangle_of_sample = nullptr);

// Total area of the mesh's triangles.
double MeshSurfaceArea(const PlyData& mesh);

}  // namespace mvs
