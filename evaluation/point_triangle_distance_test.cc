// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/point_triangle_distance.h"

#include <gtest/gtest.h>

#include <random>

namespace mvs {
namespace {

TEST(PointTriangleDistance, RegionsOfTheTriangle) {
  const Eigen::Vector3d a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  EXPECT_NEAR(PointTriangleDistance({0.5, 0.5, 3}, a, b, c), 3.0, 1e-12);           // above the interior
  EXPECT_NEAR(PointTriangleDistance({1, -1, 0}, a, b, c), 1.0, 1e-12);              // beside edge ab
  EXPECT_NEAR(PointTriangleDistance({2, 2, 0}, a, b, c), std::sqrt(2.0), 1e-12);    // beyond edge bc
  EXPECT_NEAR(PointTriangleDistance({-1, -1, 1}, a, b, c), std::sqrt(3.0), 1e-12);  // corner a
  EXPECT_NEAR(PointTriangleDistance({3, -1, 0}, a, b, c), std::sqrt(2.0), 1e-12);   // corner b
  EXPECT_NEAR(PointTriangleDistance({0.3, 0.3, 0}, a, b, c), 0.0, 1e-12);           // on it
  EXPECT_NEAR(PointTriangleDistance({5, 0, 0}, a, a, a), 5.0, 1e-12);               // degenerate
}

TEST(PointTriangleDistance, MatchesDenseBarycentricSearch) {
  std::mt19937 random(2);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d a(u(random), u(random), u(random)), b(u(random), u(random), u(random)),
        c(u(random), u(random), u(random)), p(u(random), u(random), u(random));
    double best = INFINITY;
    const int n = 300;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const double s = static_cast<double>(i) / n, t = static_cast<double>(j) / n;
        best = std::min(best, (p - (a + s * (b - a) + t * (c - a))).norm());
      }
    }
    const double exact = PointTriangleDistance(p, a, b, c);
    EXPECT_LE(exact, best + 1e-9);
    EXPECT_NEAR(exact, best, 0.02) << trial;
  }
}

}  // namespace
}  // namespace mvs
