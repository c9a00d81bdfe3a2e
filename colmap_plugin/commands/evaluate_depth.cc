// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet evaluate_depth: its options, then EvaluateWorkspaceDepthMaps and its report
// (evaluation/depth_report.h).
#include "colmap_plugin/commands/command.h"
#include "evaluation/depth_metrics.h"
#include "evaluation/depth_report.h"
#include "fusion_bridge/photometric_filter.h"

#include <iostream>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "score stereo/depth_maps/<name>.<input_type>.bin against <gt_path>/depth_maps/<name>.bin (table per view)";

int RunEvaluateDepth(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string workspace_path, gt_path, input_type = "photometric";
  std::string relative_thresholds = "0.005,0.01,0.02", range_thresholds = "0.005,0.01,0.02";
  bool per_view = true;
  DepthEvaluationOptions evaluation;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("workspace_path", po::value<std::string>(&workspace_path)->required(), "COLMAP dense workspace")
      ("gt_path", po::value<std::string>(&gt_path)->required(), "folder with depth_maps/<name>.bin ground truth")
      ("input_type", po::value<std::string>(&input_type)->default_value(input_type),
       "photometric | geometric | unrefined (any type of map in stereo/depth_maps)")
      ("Evaluation.relative_thresholds", po::value<std::string>(&relative_thresholds)->default_value(relative_thresholds),
       "report the share of pixels with |d - d_gt| / d_gt within each")
      ("Evaluation.range_thresholds", po::value<std::string>(&range_thresholds)->default_value(range_thresholds),
       "report the share of pixels with |d - d_gt| / (depth_max - depth_min) within each")
      ("Evaluation.depth_min", po::value<double>(&evaluation.depth_min)->default_value(evaluation.depth_min),
       "depth range for range-relative errors (-1 = each view's sparse range)")
      ("Evaluation.depth_max", po::value<double>(&evaluation.depth_max)->default_value(evaluation.depth_max), "")
      ("Evaluation.per_view", po::value<bool>(&per_view)->default_value(per_view), "print a row per view");
  // clang-format on
  if (!ParseCommandOptions("evaluate_depth", kSummary, options, argc, argv)) return 0;
  if (input_type.empty() || input_type.find_first_of("/. ") != std::string::npos) {
    throw std::runtime_error("evaluate_depth: --input_type must be a map type such as photometric or geometric, got '" +
                             input_type + "'");
  }
  evaluation.relative_thresholds = ParseConfidenceThresholds(relative_thresholds);
  evaluation.range_thresholds = ParseConfidenceThresholds(range_thresholds);
  evaluation.Check();

  const Workspace workspace(workspace_path, /*check_images=*/false);
  const WorkspaceDepthEvaluation result = EvaluateWorkspaceDepthMaps(workspace, gt_path, input_type, evaluation);
  CheckSomeViewHasDepthMaps(result, workspace, input_type);
  std::cout << WorkspaceDepthReport(result, evaluation, input_type, per_view) << std::flush;
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("evaluate_depth", RunEvaluateDepth, kSummary);

}  // namespace mvs
