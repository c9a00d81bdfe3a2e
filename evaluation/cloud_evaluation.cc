// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/cloud_evaluation.h"

#include "colmap_plugin/formats/key_value_file.h"
#include "colmap_plugin/formats/ply.h"

#include <cstdio>
#include <stdexcept>

namespace mvs {

void CloudEvaluationOptions::Check() const {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("evaluate_cloud: " + what); };
  if (input_path.empty()) fail("--input_path is empty");
  if (gt_mesh_path.empty() == gt_cloud_path.empty()) fail("give exactly one of --gt_mesh_path and --gt_cloud_path");
  if ((threshold > 0) == (threshold_share_of_extent > 0)) {
    fail("give one of --threshold and --threshold_share_of_extent, > 0");
  }
  if (threshold_share_of_extent > 0 && scene_info_path.empty()) {
    fail("--threshold_share_of_extent needs --scene_info_path (a scene's gt/scene_info.txt)");
  }
}

double CloudEvaluationOptions::Threshold() const {
  if (threshold > 0) return threshold;
  const double extent = KeyValueFileNumber(scene_info_path, "extent");
  if (!(extent > 0)) throw std::runtime_error(scene_info_path + ": the extent must be > 0");
  return threshold_share_of_extent * extent;
}

CloudMetrics EvaluateCloudFiles(const CloudEvaluationOptions& o) {
  o.Check();
  const double threshold = o.Threshold();
  const PlyData cloud = ReadPly(o.input_path);
  if (!o.gt_mesh_path.empty()) {
    const PlyData mesh = ReadPly(o.gt_mesh_path);
    if (mesh.faces.empty()) throw std::runtime_error(o.gt_mesh_path + ": has no faces; use --gt_cloud_path for clouds");
    return EvaluatePointCloudAgainstMesh(cloud.vertices, mesh, threshold, o.sampling, o.num_threads);
  }
  return EvaluatePointCloud(cloud.vertices, ReadPly(o.gt_cloud_path).vertices, threshold, o.num_threads);
}

std::string CloudMetricsReport(const CloudMetrics& m, const CloudEvaluationOptions& o) {
  char line[512];
  std::string out;
  const auto add = [&](const char* format, auto... values) {
    std::snprintf(line, sizeof(line), format, values...);
    out += line;
  };
  add("%-22s %s\n", "reconstruction", o.input_path.c_str());
  add("%-22s %s\n", "ground truth", (o.gt_mesh_path.empty() ? o.gt_cloud_path : o.gt_mesh_path).c_str());
  add("%-22s %zu\n", "points", m.num_points);
  add("%-22s %zu\n", "ground-truth points", m.num_gt_points);
  add("%-22s %.6g\n", "threshold", m.threshold);
  add("%-22s %.6g / %.6g\n", "accuracy mean / median", m.accuracy_mean, m.accuracy_median);
  add("%-22s %.6g / %.6g\n", "complet. mean / median", m.completeness_mean, m.completeness_median);
  add("%-22s %.2f %%\n", "precision", 100.0 * m.precision);
  add("%-22s %.2f %%\n", "recall", 100.0 * m.recall);
  add("%-22s %.2f %%\n", "F-score", 100.0 * m.fscore);
  return out;
}

std::string CloudMetricsLine(const CloudMetrics& m) {
  char line[256];
  std::snprintf(line, sizeof(line), "points %zu precision %.1f recall %.1f F-score %.1f", m.num_points,
                100.0 * m.precision, 100.0 * m.recall, 100.0 * m.fscore);
  return line;
}

}  // namespace mvs
