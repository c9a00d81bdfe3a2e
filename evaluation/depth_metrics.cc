// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/depth_metrics.h"

#include "evaluation/statistics.h"

#include "view_selection/depth_range.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <stdexcept>

namespace mvs {

namespace fs = std::filesystem;

void DepthEvaluationOptions::Check() const {
  for (const auto* thresholds : {&relative_thresholds, &range_thresholds}) {
    for (const double t : *thresholds) {
      if (!(t > 0.0)) throw std::runtime_error("depth evaluation: thresholds must be > 0");
    }
  }
  if (depth_min > 0.0 && depth_max > 0.0 && depth_min >= depth_max) {
    throw std::runtime_error("depth evaluation: depth_min must be < depth_max");
  }
}

DepthErrorAccumulator::DepthErrorAccumulator(const DepthEvaluationOptions& options) : options_(options) {
  options_.Check();
}

namespace {

void CheckDepthMap(const MatFile& map, const std::string& what, const std::string& name) {
  if (map.empty() || map.channels() != 1) {
    throw std::runtime_error(name + ": " + what + " must be a non-empty 1-channel depth map (got " +
                             std::to_string(map.width()) + "x" + std::to_string(map.height()) + "x" +
                             std::to_string(map.channels()) + ")");
  }
}

}  // namespace

void DepthErrorAccumulator::Add(const MatFile& predicted, const MatFile& ground_truth, const std::string& name,
                                double depth_min, double depth_max) {
  CheckDepthMap(predicted, "the prediction", name);
  CheckDepthMap(ground_truth, "the ground truth", name);
  const int w = predicted.width(), h = predicted.height();
  const int gw = ground_truth.width(), gh = ground_truth.height();
  const auto gt_at = [&](int r, int c) {
    return static_cast<double>(ground_truth.at(TruthIndex(r, h, gh), TruthIndex(c, w, gw)));
  };

  double range_min = depth_min > 0.0 ? depth_min : options_.depth_min;
  double range_max = depth_max > 0.0 ? depth_max : options_.depth_max;
  if (range_min <= 0.0 || range_max <= 0.0) {
    double lo = INFINITY, hi = 0.0;
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        const double g = gt_at(r, c);
        if (g > 0.0) {
          lo = std::min(lo, g);
          hi = std::max(hi, g);
        }
      }
    }
    if (range_min <= 0.0) range_min = lo;
    if (range_max <= 0.0) range_max = hi;
  }
  const double range = range_max - range_min;

  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const double g = gt_at(r, c);
      const double d = predicted.at(r, c);
      if (!(g > 0.0)) {
        if (d > 0.0) ++num_predicted_without_gt_;
        continue;
      }
      ++num_gt_valid_;
      if (!(d > 0.0)) continue;
      const double error = std::abs(d - g);
      abs_errors_.push_back(static_cast<float>(error));
      relative_errors_.push_back(static_cast<float>(error / g));
      range_errors_.push_back(static_cast<float>(range > 0.0 ? error / range : error / g));
    }
  }
}

void DepthErrorAccumulator::AddMissing(const MatFile& ground_truth) {
  num_gt_valid_ += static_cast<size_t>(
      std::count_if(ground_truth.data().begin(), ground_truth.data().end(), [](float g) { return g > 0.0f; }));
}

namespace {

double Mean(const std::vector<float>& values) {
  if (values.empty()) return 0.0;
  return std::accumulate(values.begin(), values.end(), 0.0) / values.size();
}

void Fractions(const std::vector<float>& errors, const std::vector<double>& thresholds, size_t num_gt,
               std::vector<double>* accurate, std::vector<double>* recall) {
  for (const double t : thresholds) {
    const size_t within =
        static_cast<size_t>(std::count_if(errors.begin(), errors.end(), [t](float e) { return e <= t; }));
    accurate->push_back(errors.empty() ? 0.0 : static_cast<double>(within) / errors.size());
    recall->push_back(num_gt == 0 ? 0.0 : static_cast<double>(within) / num_gt);
  }
}

}  // namespace

DepthMetrics DepthErrorAccumulator::Metrics() const {
  DepthMetrics metrics;
  metrics.num_gt_valid = num_gt_valid_;
  metrics.num_predicted = abs_errors_.size();
  metrics.num_predicted_without_gt = num_predicted_without_gt_;
  metrics.completeness = num_gt_valid_ == 0 ? 0.0 : static_cast<double>(abs_errors_.size()) / num_gt_valid_;
  metrics.mean_abs_error = Mean(abs_errors_);
  metrics.median_abs_error = Median(abs_errors_);
  metrics.mean_relative_error = Mean(relative_errors_);
  metrics.median_relative_error = Median(relative_errors_);
  metrics.mean_range_error = Mean(range_errors_);
  metrics.median_range_error = Median(range_errors_);
  metrics.relative_thresholds = options_.relative_thresholds;
  Fractions(relative_errors_, options_.relative_thresholds, num_gt_valid_, &metrics.accurate_fraction_relative,
            &metrics.recall_relative);
  metrics.range_thresholds = options_.range_thresholds;
  Fractions(range_errors_, options_.range_thresholds, num_gt_valid_, &metrics.accurate_fraction_range,
            &metrics.recall_range);
  return metrics;
}

DepthMetrics EvaluateDepthMap(const MatFile& predicted, const MatFile& ground_truth,
                              const DepthEvaluationOptions& options) {
  DepthErrorAccumulator accumulator(options);
  accumulator.Add(predicted, ground_truth);
  return accumulator.Metrics();
}

std::string GroundTruthDepthMapPath(const std::string& gt_path, const std::string& name) {
  return (fs::path(gt_path) / "depth_maps" / (name + ".bin")).string();
}

WorkspaceDepthEvaluation EvaluateWorkspaceDepthMaps(const Workspace& workspace, const std::string& gt_path,
                                                    const std::string& input_type,
                                                    const DepthEvaluationOptions& options) {
  options.Check();
  if (!fs::is_directory(fs::path(gt_path) / "depth_maps")) {
    throw std::runtime_error(gt_path + ": no depth_maps/ folder of ground truth");
  }
  WorkspaceDepthEvaluation evaluation;
  DepthErrorAccumulator overall(options);
  for (const View& view : workspace.views()) {
    const std::string gt_file = GroundTruthDepthMapPath(gt_path, view.name);
    if (!fs::exists(gt_file)) {
      evaluation.without_ground_truth.push_back(view.name);
      continue;
    }
    const MatFile ground_truth = ReadMatFile(gt_file, 1);
    const std::string predicted_file = workspace.DepthMapPath(view.name, input_type);
    double depth_min = options.depth_min, depth_max = options.depth_max;
    if (depth_min <= 0.0 || depth_max <= 0.0) {
      DepthRangeOptions range_options;
      range_options.depth_min = options.depth_min > 0.0 ? options.depth_min : -1.0;
      range_options.depth_max = options.depth_max > 0.0 ? options.depth_max : -1.0;
      try {
        const DepthRange range = ComputeDepthRange(view, workspace.model(), range_options);
        depth_min = range.min;
        depth_max = range.max;
      } catch (const std::runtime_error&) {
        // Too few sparse points: the ground truth's own range stands in (documented in the header).
      }
    }
    DepthErrorAccumulator accumulator(options);
    if (!fs::exists(predicted_file)) {
      evaluation.without_prediction.push_back(view.name);
      accumulator.AddMissing(ground_truth);
      overall.AddMissing(ground_truth);
    } else {
      const MatFile predicted = ReadMatFile(predicted_file, 1);
      accumulator.Add(predicted, ground_truth, predicted_file, depth_min, depth_max);
      overall.Add(predicted, ground_truth, predicted_file, depth_min, depth_max);  // each view's own range
    }
    evaluation.views.emplace_back(view.name, accumulator.Metrics());
  }
  if (evaluation.views.empty()) {
    throw std::runtime_error(gt_path + "/depth_maps: no ground-truth depth map matches a view of " + workspace.path());
  }
  evaluation.overall = overall.Metrics();
  return evaluation;
}

}  // namespace mvs
