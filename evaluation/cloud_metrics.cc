// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/cloud_metrics.h"

#include "evaluation/nearest_neighbor.h"
#include "evaluation/point_triangle_distance.h"
#include "evaluation/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <thread>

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

double Mean(const std::vector<double>& values) {
  return std::accumulate(values.begin(), values.end(), 0.0) / values.size();
}

double FractionWithin(const std::vector<double>& distances, double threshold) {
  return static_cast<double>(
             std::count_if(distances.begin(), distances.end(), [threshold](double d) { return d < threshold; })) /
         distances.size();
}

CloudMetrics Summarize(const std::vector<double>& accuracy, const std::vector<double>& completeness, double threshold) {
  CloudMetrics metrics;
  metrics.threshold = threshold;
  metrics.num_points = accuracy.size();
  metrics.num_gt_points = completeness.size();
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

template <typename Function>
void ParallelFor(size_t n, int num_threads, const Function& function) {
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const size_t wanted = static_cast<size_t>(num_threads > 0 ? num_threads : hardware);
  const size_t num_chunks = std::max<size_t>(1, std::min(wanted, n / 1000 + 1));
  const size_t chunk = (n + num_chunks - 1) / num_chunks;
  const auto work = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) function(i);
  };
  std::vector<std::thread> threads;
  for (size_t k = 1; k < num_chunks; ++k) threads.emplace_back(work, k * chunk, std::min(n, (k + 1) * chunk));
  work(0, std::min(n, chunk));
  for (std::thread& thread : threads) thread.join();
}

// Candidate faces per query: those of the nearest samples. The nearest face of a point near the surface
// always holds one of them unless it is far smaller than the sample spacing (then its neighbours are as near).
constexpr size_t kCandidateSamples = 16;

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
  return Summarize(accuracy, completeness, threshold);
}

CloudMetrics EvaluatePointCloudAgainstMesh(const std::vector<Eigen::Vector3f>& points, const PlyData& mesh,
                                           double threshold, MeshSamplingOptions sampling, int num_threads) {
  if (!(threshold > 0.0)) throw std::runtime_error("cloud evaluation: threshold must be > 0");
  if (!(sampling.point_spacing > 0.0) && sampling.num_samples == 0) sampling.point_spacing = threshold / 4.0;
  CheckCloud(points, "reconstruction");
  std::vector<int> face_of_sample;
  const std::vector<Eigen::Vector3f> samples = SampleMeshSurface(mesh, sampling, &face_of_sample);
  CheckCloud(samples, "ground-truth mesh sampling");
  const PointKdTree sample_tree(samples);
  std::vector<double> accuracy(points.size());
  ParallelFor(points.size(), num_threads, [&](size_t i) {
    const Eigen::Vector3d p = points[i].cast<double>();
    double best = INFINITY;
    int last_face = -1;
    for (const size_t s : sample_tree.KNearest(points[i], kCandidateSamples)) {
      const int f = face_of_sample[s];
      if (f == last_face) continue;  // neighbouring samples often share a face
      last_face = f;
      const Eigen::Vector3i& face = mesh.faces[f];
      best = std::min(
          best, PointTriangleDistance(p, mesh.vertices[face[0]].cast<double>(), mesh.vertices[face[1]].cast<double>(),
                                      mesh.vertices[face[2]].cast<double>()));
    }
    accuracy[i] = best;
  });
  const PointKdTree tree(points);
  return Summarize(accuracy, tree.NearestDistances(samples, num_threads), threshold);
}

}  // namespace mvs
