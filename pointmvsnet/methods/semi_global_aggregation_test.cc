// SPDX-License-Identifier: BSD-3-Clause
// Semi-global aggregation carries the plane of the few pixels whose cost is clear into the ambiguous pixels
// around them, and keeps a depth edge where the guide image has one.
#include "pointmvsnet/methods/semi_global_aggregation.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <stdexcept>

namespace mvs {
namespace {

constexpr int kWidth = 48, kHeight = 36, kPlanes = 16;
constexpr int kLeftPlane = 4, kRightPlane = 11, kEdgeColumn = 24;

int TruePlane(int c) { return c < kEdgeColumn ? kLeftPlane : kRightPlane; }

// Noisy, flat cost curves everywhere; only one pixel in five, at random, has a clear minimum at its true plane.
std::vector<cv::Mat> AmbiguousCosts() {
  std::mt19937 random(7);
  std::uniform_real_distribution<float> noise(0.45f, 0.47f);
  std::bernoulli_distribution clear(0.2);
  std::vector<cv::Mat> costs(kPlanes);
  for (cv::Mat& plane : costs) plane.create(kHeight, kWidth, CV_32F);
  for (int r = 0; r < kHeight; ++r)
    for (int c = 0; c < kWidth; ++c) {
      const bool is_clear = clear(random);
      for (int d = 0; d < kPlanes; ++d) {
        float cost = noise(random);
        if (is_clear && d == TruePlane(c)) cost = 0.05f;
        costs[d].at<float>(r, c) = cost;
      }
    }
  return costs;
}

cv::Mat EdgeGuide() {
  cv::Mat guide(kHeight, kWidth, CV_32F, cv::Scalar(40.0f));
  guide.colRange(kEdgeColumn, kWidth).setTo(160.0f);
  return guide;
}

int Winner(const std::vector<cv::Mat>& costs, int r, int c) {
  int best = 0;
  for (int d = 1; d < kPlanes; ++d)
    if (costs[d].at<float>(r, c) < costs[best].at<float>(r, c)) best = d;
  return best;
}

// Share of the pixels of the columns [first, end) whose winner is within one plane of the truth (the small penalty
// lets a surface slant by a plane between neighbours).
double ShareRight(const std::vector<cv::Mat>& costs, int first_column, int end_column) {
  int right = 0, all = 0;
  for (int r = 0; r < kHeight; ++r)
    for (int c = first_column; c < end_column; ++c) right += std::abs(Winner(costs, r, c) - TruePlane(c)) <= 1, ++all;
  return static_cast<double>(right) / all;
}

TEST(SemiGlobalAggregation, CarriesClearPixelsIntoAmbiguousOnesAndKeepsTheImagesEdge) {
  const std::vector<cv::Mat> costs = AmbiguousCosts();
  EXPECT_LT(ShareRight(costs, 0, kWidth), 0.4);  // winner-take-all alone: the clear fifth and chance
  for (const int paths : {4, 8}) {
    SemiGlobalOptions options;
    options.num_paths = paths;
    const std::vector<cv::Mat> aggregated = AggregateSemiGlobally(costs, EdgeGuide(), options);
    ASSERT_EQ(aggregated.size(), costs.size());
    EXPECT_EQ(aggregated.front().size(), costs.front().size());
    EXPECT_GT(ShareRight(aggregated, 0, kWidth), 0.95) << paths << " paths";
    // The two columns on each side of the edge keep their own side's plane.
    EXPECT_GT(ShareRight(aggregated, kEdgeColumn - 2, kEdgeColumn + 2), 0.9) << paths << " paths";
  }
}

TEST(SemiGlobalAggregation, WithoutAnEdgeInTheImageTheLargePenaltyHoldsTheJumpBack) {
  // The same costs with a flat guide: the jump costs the full large penalty, so fewer columns by the edge keep
  // their plane than with the guide's edge.
  const std::vector<cv::Mat> costs = AmbiguousCosts();
  SemiGlobalOptions options;
  options.large_penalty = 1.0;
  const cv::Mat flat(kHeight, kWidth, CV_32F, cv::Scalar(100.0f));
  const double flat_share = ShareRight(AggregateSemiGlobally(costs, flat, options), kEdgeColumn - 3, kEdgeColumn + 3);
  const double edge_share =
      ShareRight(AggregateSemiGlobally(costs, EdgeGuide(), options), kEdgeColumn - 3, kEdgeColumn + 3);
  EXPECT_GT(edge_share, flat_share + 0.1);
}

TEST(SemiGlobalAggregation, ZeroPenaltiesLeaveEachPixelsWinner) {
  // With P1 = P2 = 0 every path adds a constant per pixel: the winners are those of the costs themselves.
  const std::vector<cv::Mat> costs = AmbiguousCosts();
  SemiGlobalOptions options;
  options.small_penalty = 0;
  options.large_penalty = 0;
  const std::vector<cv::Mat> aggregated = AggregateSemiGlobally(costs, EdgeGuide(), options);
  int same = 0;
  for (int r = 0; r < kHeight; ++r)
    for (int c = 0; c < kWidth; ++c) same += Winner(aggregated, r, c) == Winner(costs, r, c);
  EXPECT_EQ(same, kWidth * kHeight);
}

TEST(SemiGlobalAggregation, RejectsBadOptionsAndInputs) {
  const std::vector<cv::Mat> costs = AmbiguousCosts();
  SemiGlobalOptions options;
  options.num_paths = 6;
  EXPECT_THROW(AggregateSemiGlobally(costs, EdgeGuide(), options), std::invalid_argument);
  options = {};
  options.large_penalty = options.small_penalty / 2;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = {};
  EXPECT_THROW(AggregateSemiGlobally({}, EdgeGuide(), options), std::invalid_argument);
  EXPECT_THROW(AggregateSemiGlobally(costs, cv::Mat(kHeight, kWidth + 1, CV_32F), options), std::invalid_argument);
  std::vector<cv::Mat> mixed = costs;
  mixed[3] = cv::Mat(kHeight - 1, kWidth, CV_32F, cv::Scalar(0));
  EXPECT_THROW(AggregateSemiGlobally(mixed, EdgeGuide(), options), std::invalid_argument);
}

}  // namespace
}  // namespace mvs
