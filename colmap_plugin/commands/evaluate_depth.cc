// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet evaluate_depth: a workspace's depth maps against ground-truth depth maps, as a table.
#include "colmap_plugin/commands/command.h"
#include "evaluation/depth_metrics.h"
#include "fusion_bridge/photometric_filter.h"

#include <cstdio>
#include <iostream>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "score stereo/depth_maps/<name>.<input_type>.bin against <gt_path>/depth_maps/<name>.bin (table per view)";

void PrintRow(const std::string& name, const DepthMetrics& m) {
  std::printf("%-24s %7.1f %10.4g %10.4g %9.3f %9.3f", name.c_str(), 100.0 * m.completeness, m.mean_abs_error,
              m.median_abs_error, 100.0 * m.mean_relative_error, 100.0 * m.median_relative_error);
  for (const double f : m.accurate_fraction_relative) std::printf(" %7.1f", 100.0 * f);
  std::printf(" %8.3f", 100.0 * m.median_range_error);
  for (const double f : m.accurate_fraction_range) std::printf(" %7.1f", 100.0 * f);
  std::printf("\n");
}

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
  if (!result.views.empty() && result.without_prediction.size() == result.views.size()) {
    throw std::runtime_error("evaluate_depth: no view has a " + input_type + " depth map (" +
                             workspace.DepthMapPath(result.without_prediction.front(), input_type) +
                             " and the others)");
  }

  std::printf("%-24s %7s %10s %10s %9s %9s", "view", "compl%", "mean_abs", "med_abs", "mean_rel%", "med_rel%");
  for (const double t : evaluation.relative_thresholds) std::printf(" %6.2f%%", 100.0 * t);
  std::printf(" %8s", "med_rng%");
  for (const double t : evaluation.range_thresholds) std::printf(" r%5.2f%%", 100.0 * t);
  std::printf("\n");
  if (per_view) {
    for (const auto& [name, metrics] : result.views) PrintRow(name, metrics);
  }
  PrintRow("ALL (" + std::to_string(result.views.size()) + " views)", result.overall);
  std::printf("(threshold columns: %% of predicted pixels within; compl = predicted / ground-truth pixels)\n");
  // Whole counts, so that scripts can pool several workspaces exactly.
  std::printf("ALL counts: ground truth %zu, predicted %zu, within", result.overall.num_gt_valid,
              result.overall.num_predicted);
  for (size_t i = 0; i < evaluation.relative_thresholds.size(); ++i) {
    std::printf(" %g: %.0f", evaluation.relative_thresholds[i],
                result.overall.accurate_fraction_relative[i] * static_cast<double>(result.overall.num_predicted));
  }
  std::printf("\n");
  if (!result.without_prediction.empty()) {
    std::cout << result.without_prediction.size() << " view(s) have ground truth but no " << input_type
              << " depth map (scored as empty), e.g. " << result.without_prediction.front() << std::endl;
  }
  if (!result.without_ground_truth.empty()) {
    std::cout << result.without_ground_truth.size() << " view(s) without ground truth were skipped" << std::endl;
  }
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("evaluate_depth", RunEvaluateDepth, kSummary);

}  // namespace mvs
