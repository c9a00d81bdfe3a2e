#include "evaluation/cloud_metrics.h"

#include "evaluation/nearest_neighbor.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace mvs {

namespace {

void CheckCloud(const std::vector<Eigen::Vector3f>& points, const char* what) {
  if (points.empty()) throw std::runtime_error(std::string("cloud evaluation: the ") + what + " has no points");
  const size_t bad = static_cast<size_t>(
      std::count_if(points.begin(), points.end(), [](const Eigen::Vector3f& p) { return !p.allFinite(); }));
  if (bad > 0) {
    throw std::runtime_error(std::string("cloud evaluation: the ") + what + " has " + std::to_string(bad) +
                             " non-finite point(s) of " + std::to_string(points.size()) +
                             " (NaN depths fused into points?)");
  }
}

double Median(std::vector<double> values) {
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + mid));
}

double Mean(const std::vector<double>& values) {
  return std::accumulate(values.begin(), values.end(), 0.0) / values.size();
}

double FractionWithin(const std::vector<double>& distances, double threshold) {
  return static_cast<double>(std::count_if(distances.begin(), distances.end(),
                                           [threshold](double d) { return d < threshold; })) /
         distances.size();
}

}  // namespace

CloudMetrics EvaluatePointCloud(const std::vector<Eigen::Vector3f>& points,
                                const std::vector<Eigen::Vector3f>& gt_points, double threshold, int num_threads) {
  if (!(threshold > 0.0)) throw std::runtime_error("cloud evaluation: threshold must be > 0");
  CheckCloud(points, "reconstruction");
  CheckCloud(gt_points, "ground truth");
  const PointKdTree gt_tree(gt_points);
  const PointKdTree tree(points);
  const std::vector<double> accuracy = gt_tree.NearestDistances(points, num_threads);
  const std::vector<double> completeness = tree.NearestDistances(gt_points, num_threads);
  CloudMetrics metrics;
  metrics.threshold = threshold;
  metrics.num_points = points.size();
  metrics.num_gt_points = gt_points.size();
  metrics.accuracy_mean = Mean(accuracy);
  metrics.accuracy_median = Median(accuracy);
  metrics.completeness_mean = Mean(completeness);
  metrics.completeness_median = Median(completeness);
  metrics.precision = FractionWithin(accuracy, threshold);
  metrics.recall = FractionWithin(completeness, threshold);
  const double sum = metrics.precision + metrics.recall;
  metrics.fscore = sum > 0.0 ? 2.0 * metrics.precision * metrics.recall / sum : 0.0;
  return metrics;
}

CloudMetrics EvaluatePointCloudAgainstMesh(const std::vector<Eigen::Vector3f>& points, const PlyData& mesh,
                                           double threshold, MeshSamplingOptions sampling, int num_threads) {
  if (!(threshold > 0.0)) throw std::runtime_error("cloud evaluation: threshold must be > 0");
  if (!(sampling.point_spacing > 0.0) && sampling.num_samples == 0) sampling.point_spacing = threshold / 10.0;
  return EvaluatePointCloud(points, SampleMeshSurface(mesh, sampling), threshold, num_threads);
}

}  // namespace mvs
