// SPDX-License-Identifier: BSD-3-Clause
// Nearest-neighbour distances between point sets, through a nanoflann k-d tree.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace mvs {

class PointKdTree {
 public:
  // Keeps a reference to `points`: they must outlive the tree. Throws when empty.
  explicit PointKdTree(const std::vector<Eigen::Vector3f>& points);
  ~PointKdTree();
  PointKdTree(const PointKdTree&) = delete;
  PointKdTree& operator=(const PointKdTree&) = delete;

  // Euclidean distance from `query` to its nearest point, and that point's index.
  double NearestDistance(const Eigen::Vector3f& query, size_t* index = nullptr) const;
  // Indices of the k nearest points, nearest first (fewer when the tree holds fewer).
  std::vector<size_t> KNearest(const Eigen::Vector3f& query, size_t k) const;
  // Distances of every query, computed on `num_threads` threads (-1 = hardware concurrency).
  std::vector<double> NearestDistances(const std::vector<Eigen::Vector3f>& queries, int num_threads = -1) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mvs
