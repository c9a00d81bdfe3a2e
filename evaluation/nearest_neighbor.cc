// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/nearest_neighbor.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace mvs {

namespace {

struct PointsAdaptor {
  const std::vector<Eigen::Vector3f>& points;
  size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(size_t index, size_t dim) const { return points[index][static_cast<int>(dim)]; }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;
  }
};

// Squared distances accumulate in double: large coordinates keep their precision.
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor, double>, PointsAdaptor, 3>;

}  // namespace

struct PointKdTree::Impl {
  explicit Impl(const std::vector<Eigen::Vector3f>& points)
      : adaptor{points}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    tree.buildIndex();
  }
  PointsAdaptor adaptor;
  KdTree tree;
};

PointKdTree::PointKdTree(const std::vector<Eigen::Vector3f>& points) {
  if (points.empty()) throw std::runtime_error("PointKdTree: no points to search");
  impl_ = std::make_unique<Impl>(points);
}

PointKdTree::~PointKdTree() = default;

double PointKdTree::NearestDistance(const Eigen::Vector3f& query, size_t* index) const {
  size_t nearest = 0;
  double distance_sq = 0.0;
  nanoflann::KNNResultSet<double, size_t> result(1);
  result.init(&nearest, &distance_sq);
  impl_->tree.findNeighbors(result, query.data(), nanoflann::SearchParams());
  if (index != nullptr) *index = nearest;
  return std::sqrt(distance_sq);
}

std::vector<size_t> PointKdTree::KNearest(const Eigen::Vector3f& query, size_t k) const {
  std::vector<size_t> indices(k);
  std::vector<double> distances_sq(k);
  nanoflann::KNNResultSet<double, size_t> result(k);
  result.init(indices.data(), distances_sq.data());
  impl_->tree.findNeighbors(result, query.data(), nanoflann::SearchParams());
  indices.resize(result.size());
  return indices;
}

std::vector<double> PointKdTree::NearestDistances(const std::vector<Eigen::Vector3f>& queries, int num_threads) const {
  std::vector<double> distances(queries.size());
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const size_t threads_wanted = static_cast<size_t>(num_threads > 0 ? num_threads : hardware);
  const size_t num_chunks = std::max<size_t>(1, std::min(threads_wanted, queries.size() / 10000 + 1));
  const size_t chunk = (queries.size() + num_chunks - 1) / num_chunks;
  const auto work = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) distances[i] = NearestDistance(queries[i]);
  };
  std::vector<std::thread> threads;
  for (size_t k = 1; k < num_chunks; ++k) {
    threads.emplace_back(work, k * chunk, std::min(queries.size(), (k + 1) * chunk));
  }
  work(0, std::min(queries.size(), chunk));
  for (std::thread& thread : threads) thread.join();
  return distances;
}

}  // namespace mvs
