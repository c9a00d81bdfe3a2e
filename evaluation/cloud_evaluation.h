// SPDX-License-Identifier: BSD-3-Clause
// What `evaluate_cloud` runs: a reconstruction (PLY) against a ground-truth mesh (sampled) or cloud, at a distance
// given in scene units or as a share of a scene's extent (render_scene's gt/scene_info.txt), and the report it prints.
#pragma once

#include "evaluation/cloud_metrics.h"
#include "evaluation/mesh_sampling.h"

#include <string>

namespace mvs {

struct CloudEvaluationOptions {
  std::string input_path;    // the reconstruction
  std::string gt_mesh_path;  // exactly one of these two
  std::string gt_cloud_path;
  double threshold = 0;                  // scene units; or
  double threshold_share_of_extent = 0;  // > 0: this share of the extent that scene_info_path gives
  std::string scene_info_path;           // a file with an "extent <value>" line
  MeshSamplingOptions sampling;
  int num_threads = -1;

  void Check() const;        // throws std::invalid_argument naming the option
  double Threshold() const;  // the distance in scene units (reads scene_info_path when a share is given)
};

CloudMetrics EvaluateCloudFiles(const CloudEvaluationOptions& options);

// The lines evaluate_cloud prints: the paths, counts, threshold, distances, precision, recall and F-score.
std::string CloudMetricsReport(const CloudMetrics& metrics, const CloudEvaluationOptions& options);

// One line for scripts: "points N precision P recall R F-score F" (percent, one decimal).
std::string CloudMetricsLine(const CloudMetrics& metrics);

}  // namespace mvs
