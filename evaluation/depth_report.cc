// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/depth_report.h"

#include <cstdio>
#include <stdexcept>

namespace mvs {
namespace {

// snprintf into `out`.
template <typename... Values>
void Add(std::string* out, const char* format, Values... values) {
  char text[256];
  std::snprintf(text, sizeof(text), format, values...);
  *out += text;
}

void AddRow(std::string* out, const std::string& name, const DepthMetrics& m) {
  Add(out, "%-24s %7.1f %10.4g %10.4g %9.3f %9.3f", name.c_str(), 100.0 * m.completeness, m.mean_abs_error,
      m.median_abs_error, 100.0 * m.mean_relative_error, 100.0 * m.median_relative_error);
  for (const double f : m.accurate_fraction_relative) Add(out, " %7.1f", 100.0 * f);
  Add(out, " %8.3f", 100.0 * m.median_range_error);
  for (const double f : m.accurate_fraction_range) Add(out, " %7.1f", 100.0 * f);
  *out += "\n";
}

}  // namespace

void CheckSomeViewHasDepthMaps(const WorkspaceDepthEvaluation& result, const Workspace& workspace,
                               const std::string& input_type) {
  if (!result.views.empty() && result.without_prediction.size() == result.views.size()) {
    throw std::runtime_error("evaluate_depth: no view has a " + input_type + " depth map (" +
                             workspace.DepthMapPath(result.without_prediction.front(), input_type) +
                             " and the others)");
  }
}

std::string WorkspaceDepthReport(const WorkspaceDepthEvaluation& result, const DepthEvaluationOptions& options,
                                 const std::string& input_type, bool per_view) {
  std::string out;
  Add(&out, "%-24s %7s %10s %10s %9s %9s", "view", "compl%", "mean_abs", "med_abs", "mean_rel%", "med_rel%");
  for (const double t : options.relative_thresholds) Add(&out, " %6.2f%%", 100.0 * t);
  Add(&out, " %8s", "med_rng%");
  for (const double t : options.range_thresholds) Add(&out, " r%5.2f%%", 100.0 * t);
  out += "\n";
  if (per_view) {
    for (const auto& [name, metrics] : result.views) AddRow(&out, name, metrics);
  }
  AddRow(&out, "ALL (" + std::to_string(result.views.size()) + " views)", result.overall);
  out += "(threshold columns: % of predicted pixels within; compl = predicted / ground-truth pixels)\n";
  Add(&out, "ALL counts: ground truth %zu, predicted %zu, within", result.overall.num_gt_valid,
      result.overall.num_predicted);
  for (size_t i = 0; i < options.relative_thresholds.size(); ++i) {
    Add(&out, " %g: %.0f", options.relative_thresholds[i],
        result.overall.accurate_fraction_relative[i] * static_cast<double>(result.overall.num_predicted));
  }
  out += "\n";
  if (!result.without_prediction.empty()) {
    out += std::to_string(result.without_prediction.size()) + " view(s) have ground truth but no " + input_type +
           " depth map (scored as empty), e.g. " + result.without_prediction.front() + "\n";
  }
  if (!result.without_ground_truth.empty()) {
    out += std::to_string(result.without_ground_truth.size()) + " view(s) without ground truth were skipped\n";
  }
  return out;
}

}  // namespace mvs
