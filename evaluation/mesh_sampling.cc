// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/mesh_sampling.h"

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

namespace mvs {

void MeshSamplingOptions::Check() const {
  if (!(point_spacing > 0.0) && num_samples == 0) {
    throw std::runtime_error("mesh sampling: give point_spacing > 0 or num_samples > 0");
  }
  if (point_spacing < 0.0) throw std::runtime_error("mesh sampling: point_spacing must be >= 0");
}

namespace {

double TriangleArea(const PlyData& mesh, const Eigen::Vector3i& face) {
  const Eigen::Vector3d a = mesh.vertices[face[0]].cast<double>();
  const Eigen::Vector3d b = mesh.vertices[face[1]].cast<double>();
  const Eigen::Vector3d c = mesh.vertices[face[2]].cast<double>();
  return 0.5 * (b - a).cross(c - a).norm();
}

}  // namespace

double MeshSurfaceArea(const PlyData& mesh) {
  double area = 0.0;
  for (const Eigen::Vector3i& face : mesh.faces) area += TriangleArea(mesh, face);
  return area;
}

std::vector<Eigen::Vector3f> SampleMeshSurface(const PlyData& mesh, const MeshSamplingOptions& options,
                                               std::vector<int>* triangle_of_sample) {
  options.Check();
  mesh.Check("mesh");
  if (mesh.faces.empty()) throw std::runtime_error("mesh sampling: the mesh has no faces");
  const double area = MeshSurfaceArea(mesh);
  if (!(area > 0.0) || !std::isfinite(area)) throw std::runtime_error("mesh sampling: the mesh has no surface area");
  const double density = options.point_spacing > 0.0 ? 1.0 / (options.point_spacing * options.point_spacing)
                                                     : static_cast<double>(options.num_samples) / area;
  const double expected = density * area;
  if (expected > static_cast<double>(options.max_samples)) {
    std::ostringstream message;
    message << "mesh sampling: " << expected << " samples (area " << area << ", spacing " << 1.0 / std::sqrt(density)
            << ") exceed max_samples " << options.max_samples << "; use a coarser spacing";
    throw std::runtime_error(message.str());
  }
  std::mt19937 random(options.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Eigen::Vector3f> samples;
  samples.reserve(static_cast<size_t>(expected * 1.01) + 16);
  if (triangle_of_sample != nullptr) triangle_of_sample->clear();
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    const double count_real = TriangleArea(mesh, face) * density;
    const size_t count = static_cast<size_t>(std::floor(count_real + uniform(random)));
    const Eigen::Vector3d a = mesh.vertices[face[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[face[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[face[2]].cast<double>();
    for (size_t k = 0; k < count; ++k) {
      // Uniform in the triangle: sqrt of the first variate spreads samples evenly over the area.
      const double s = std::sqrt(uniform(random));
      const double t = uniform(random);
      samples.push_back(((1.0 - s) * a + s * (1.0 - t) * b + s * t * c).cast<float>());
      if (triangle_of_sample != nullptr) triangle_of_sample->push_back(static_cast<int>(f));
    }
  }
  return samples;
}

}  // namespace mvs
