// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet evaluate_cloud: its options, then EvaluateCloudFiles (evaluation/cloud_evaluation.h) and its
// report.
#include "colmap_plugin/commands/command.h"
#include "evaluation/cloud_evaluation.h"

#include <iostream>
#include <string>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "score a point cloud (fused.ply) against a ground-truth mesh (sampled) or cloud: accuracy, completeness, F-score";

int RunEvaluateCloud(int argc, char** argv) {
  namespace po = boost::program_options;
  CloudEvaluationOptions o;
  bool one_line = false;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("input_path", po::value<std::string>(&o.input_path)->required(), "the reconstruction (PLY)")
      ("gt_mesh_path", po::value<std::string>(&o.gt_mesh_path), "ground-truth mesh (PLY with faces), sampled uniformly")
      ("gt_cloud_path", po::value<std::string>(&o.gt_cloud_path), "or a ground-truth point cloud (PLY)")
      ("threshold", po::value<double>(&o.threshold), "distance for precision / recall, in scene units")
      ("threshold_share_of_extent", po::value<double>(&o.threshold_share_of_extent),
       "or the distance as this share of the scene's extent (e.g. 0.005), read from --scene_info_path")
      ("scene_info_path", po::value<std::string>(&o.scene_info_path),
       "a rendered scene's gt/scene_info.txt (its 'extent' line)")
      ("Evaluation.point_spacing", po::value<double>(&o.sampling.point_spacing)->default_value(0.0),
       "mesh sampling spacing (0 = threshold / 10)")
      ("Evaluation.seed", po::value<uint32_t>(&o.sampling.seed)->default_value(0), "mesh sampling seed")
      ("Evaluation.num_threads", po::value<int>(&o.num_threads)->default_value(-1), "threads (-1 = all cores)")
      ("Evaluation.one_line", po::value<bool>(&one_line)->default_value(one_line),
       "print one line for scripts: points N precision P recall R F-score F (percent)");
  // clang-format on
  if (!ParseCommandOptions("evaluate_cloud", kSummary, options, argc, argv)) return 0;
  const CloudMetrics metrics = EvaluateCloudFiles(o);
  std::cout << (one_line ? CloudMetricsLine(metrics) + "\n" : CloudMetricsReport(metrics, o));
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("evaluate_cloud", RunEvaluateCloud, kSummary);

}  // namespace mvs
