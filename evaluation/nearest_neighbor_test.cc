// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/nearest_neighbor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace mvs {
namespace {

TEST(PointKdTree, MatchesBruteForce) {
  std::mt19937 random(5);
  std::normal_distribution<float> normal(0.0f, 100.0f);
  std::vector<Eigen::Vector3f> points(3000), queries(500);
  for (auto& p : points)
    p = Eigen::Vector3f(normal(random), normal(random), normal(random)) + Eigen::Vector3f(1e4f, 0, 0);
  for (auto& q : queries)
    q = Eigen::Vector3f(normal(random), normal(random), normal(random)) + Eigen::Vector3f(1e4f, 0, 0);
  const PointKdTree tree(points);
  const std::vector<double> distances = tree.NearestDistances(queries, 2);
  for (size_t i = 0; i < queries.size(); ++i) {
    double best = INFINITY;
    for (const auto& p : points) best = std::min(best, (p - queries[i]).cast<double>().norm());
    ASSERT_NEAR(distances[i], best, 1e-3 * best + 1e-3) << i;
  }
  size_t index = 99;
  EXPECT_NEAR(tree.NearestDistance(points[17], &index), 0.0, 1e-9);
  EXPECT_EQ(index, 17u);
  // The k nearest, nearest first, as brute force orders them.
  const std::vector<size_t> nearest = tree.KNearest(queries[3], 5);
  ASSERT_EQ(nearest.size(), 5u);
  std::vector<size_t> order(points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::partial_sort(order.begin(), order.begin() + 5, order.end(), [&](size_t a, size_t b) {
    return (points[a] - queries[3]).squaredNorm() < (points[b] - queries[3]).squaredNorm();
  });
  for (int k = 0; k < 5; ++k) EXPECT_EQ(nearest[k], order[k]);
  EXPECT_EQ(
      PointKdTree(std::vector<Eigen::Vector3f>(points.begin(), points.begin() + 2)).KNearest(queries[0], 5).size(), 2u);
  EXPECT_THROW(PointKdTree(std::vector<Eigen::Vector3f>()), std::runtime_error);
}

}  // namespace
}  // namespace mvs
