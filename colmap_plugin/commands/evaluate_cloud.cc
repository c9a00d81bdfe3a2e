// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet evaluate_cloud: a fused point cloud against a ground-truth mesh or cloud (Tanks and Temples
// precision / recall / F-score at a threshold, and the distances both ways).
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/formats/ply.h"
#include "evaluation/cloud_metrics.h"

#include <cstdio>
#include <stdexcept>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "score a point cloud (fused.ply) against a ground-truth mesh (sampled) or cloud: accuracy, completeness, F-score";

int RunEvaluateCloud(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string input_path, gt_mesh_path, gt_cloud_path;
  double threshold = 0.0;
  MeshSamplingOptions sampling;
  int num_threads = -1;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("input_path", po::value<std::string>(&input_path)->required(), "the reconstruction (PLY)")
      ("gt_mesh_path", po::value<std::string>(&gt_mesh_path), "ground-truth mesh (PLY with faces), sampled uniformly")
      ("gt_cloud_path", po::value<std::string>(&gt_cloud_path), "or a ground-truth point cloud (PLY)")
      ("threshold", po::value<double>(&threshold)->required(), "distance for precision / recall, in scene units")
      ("Evaluation.point_spacing", po::value<double>(&sampling.point_spacing)->default_value(0.0),
       "mesh sampling spacing (0 = threshold / 10)")
      ("Evaluation.seed", po::value<uint32_t>(&sampling.seed)->default_value(0), "mesh sampling seed")
      ("Evaluation.num_threads", po::value<int>(&num_threads)->default_value(-1), "threads (-1 = all cores)");
  // clang-format on
  if (!ParseCommandOptions("evaluate_cloud", kSummary, options, argc, argv)) return 0;
  if (gt_mesh_path.empty() == gt_cloud_path.empty()) {
    throw std::runtime_error("evaluate_cloud: give exactly one of --gt_mesh_path and --gt_cloud_path");
  }
  if (!(threshold > 0.0)) throw std::runtime_error("evaluate_cloud: --threshold must be > 0");

  const PlyData cloud = ReadPly(input_path);
  CloudMetrics m;
  if (!gt_mesh_path.empty()) {
    const PlyData mesh = ReadPly(gt_mesh_path);
    if (mesh.faces.empty()) throw std::runtime_error(gt_mesh_path + ": has no faces; use --gt_cloud_path for clouds");
    m = EvaluatePointCloudAgainstMesh(cloud.vertices, mesh, threshold, sampling, num_threads);
  } else {
    m = EvaluatePointCloud(cloud.vertices, ReadPly(gt_cloud_path).vertices, threshold, num_threads);
  }
  std::printf("%-22s %s\n", "reconstruction", input_path.c_str());
  std::printf("%-22s %s\n", "ground truth", (gt_mesh_path.empty() ? gt_cloud_path : gt_mesh_path).c_str());
  std::printf("%-22s %zu\n", "points", m.num_points);
  std::printf("%-22s %zu\n", "ground-truth points", m.num_gt_points);
  std::printf("%-22s %.6g\n", "threshold", m.threshold);
  std::printf("%-22s %.6g / %.6g\n", "accuracy mean / median", m.accuracy_mean, m.accuracy_median);
  std::printf("%-22s %.6g / %.6g\n", "complet. mean / median", m.completeness_mean, m.completeness_median);
  std::printf("%-22s %.2f %%\n", "precision", 100.0 * m.precision);
  std::printf("%-22s %.2f %%\n", "recall", 100.0 * m.recall);
  std::printf("%-22s %.2f %%\n", "F-score", 100.0 * m.fscore);
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("evaluate_cloud", RunEvaluateCloud, kSummary);

}  // namespace mvs
