// SPDX-License-Identifier: BSD-3-Clause
// Point cloud against ground truth, as Tanks and Temples scores it: precision (share of reconstructed points
// within `threshold` of the ground truth), recall (share of ground-truth points within `threshold` of the
// reconstruction) and their harmonic mean, the F-score; plus the distance statistics both ways.
#pragma once

#include "colmap_plugin/formats/ply.h"
#include "evaluation/mesh_sampling.h"

#include <Eigen/Core>

#include <vector>

namespace mvs {

struct CloudMetrics {
  double threshold = 0.0;
  size_t num_points = 0;       // reconstructed
  size_t num_gt_points = 0;    // ground truth (mesh samples)
  double accuracy_mean = 0.0;  // distance of each reconstructed point to the ground truth
  double accuracy_median = 0.0;
  double completeness_mean = 0.0;  // distance of each ground-truth point to the reconstruction
  double completeness_median = 0.0;
  double precision = 0.0;
  double recall = 0.0;
  double fscore = 0.0;
};

// Both clouds must be non-empty and finite (errors say how many points are not). threshold > 0.
CloudMetrics EvaluatePointCloud(const std::vector<Eigen::Vector3f>& points,
                                const std::vector<Eigen::Vector3f>& gt_points, double threshold, int num_threads = -1);

// Against a mesh: accuracy is the exact distance of each point to the mesh's triangles (candidates found through
// the samples), completeness / recall use SampleMeshSurface samples of the mesh (point_spacing 0 and
// num_samples 0 -> spacing threshold / 4; the density sets only how finely recall is resolved).
CloudMetrics EvaluatePointCloudAgainstMesh(const std::vector<Eigen::Vector3f>& points, const PlyData& mesh,
                                           double threshold, MeshSamplingOptions sampling = {}, int num_threads = -1);

}  // namespace mvs
