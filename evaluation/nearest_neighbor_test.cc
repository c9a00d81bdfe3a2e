#include "evaluation/nearest_neighbor.h"

#include <gtest/gtest.h>

#include <random>

namespace mvs {
namespace {

TEST(PointKdTree, MatchesBruteForce) {
  std::mt19937 random(5);
  std::normal_distribution<float> normal(0.0f, 100.0f);
  std::vector<Eigen::Vector3f> points(3000), queries(500);
  for (auto& p : points) p = Eigen::Vector3f(normal(random), normal(random), normal(random)) + Eigen::Vector3f(1e4f, 0, 0);
  for (auto& q : queries) q = Eigen::Vector3f(normal(random), normal(random), normal(random)) + Eigen::Vector3f(1e4f, 0, 0);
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
  EXPECT_THROW(PointKdTree(std::vector<Eigen::Vector3f>()), std::runtime_error);
}

}  // namespace
}  // namespace mvs
