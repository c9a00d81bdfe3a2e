// SPDX-License-Identifier: BSD-3-Clause
// The miss budget's classes and counts on hand-made maps.
#include "evaluation/miss_budget.h"

#include <gtest/gtest.h>

namespace mvs {
namespace {

TEST(MissBudget, EachPixelGoesToTheFirstClassThatHolds) {
  // 10 x 4 map, truth 4 except column 9 (8): columns 7-9 are within 2 pixels of that jump. Range [2, 10].
  const int w = 10, h = 4;
  cv::Mat truth(h, w, CV_32F, cv::Scalar(4.0f));
  truth.col(9).setTo(8.0f);
  cv::Mat seen = truth.clone(), all_seen = truth.clone();
  seen.row(0).setTo(0.0f);  // row 0: no source sees it
  all_seen.row(0).setTo(0.0f);
  all_seen.row(2).setTo(0.0f);  // row 2: only some sources
  std::vector<float> depth(truth.begin<float>(), truth.end<float>()), coarse = depth;
  auto at = [&](std::vector<float>& map, int r, int c) -> float& { return map[static_cast<size_t>(r) * w + c]; };
  for (int c = 0; c < w; ++c) at(depth, 0, c) = 6.0f;                  // unseen: all wrong
  for (int c = 0; c < 7; ++c) at(coarse, 1, c) = 4.0f + 0.06f * 8.0f;  // row 1: coarse beyond 5 % of the range
  at(depth, 1, 0) = 4.0f * 1.015f;                                     // one miss among the coarse failures
  at(depth, 2, 0) = 0.0f;                                              // no depth: two misses among the partly seen
  at(depth, 2, 1) = 0.0f;
  at(depth, 3, 0) = 4.0f * 1.02f;   // one miss among the fully seen
  at(depth, 3, 1) = 4.0f * 1.009f;  // within 1 %: not a miss
  MissBudget budget;
  budget.Add(w, h, depth, coarse, truth, seen, all_seen, 2.0, 10.0);
  EXPECT_EQ(budget.num_valid(), 40u);
  EXPECT_EQ(budget.pixels(MissBudget::kUnseen), 10u);
  EXPECT_EQ(budget.misses(MissBudget::kUnseen), 10u);
  EXPECT_EQ(budget.pixels(MissBudget::kEdge), 9u);
  EXPECT_EQ(budget.misses(MissBudget::kEdge), 0u);
  EXPECT_EQ(budget.pixels(MissBudget::kCoarseOff), 7u);
  EXPECT_EQ(budget.misses(MissBudget::kCoarseOff), 1u);
  EXPECT_EQ(budget.pixels(MissBudget::kSeenBySome), 7u);
  EXPECT_EQ(budget.misses(MissBudget::kSeenBySome), 2u);
  EXPECT_EQ(budget.pixels(MissBudget::kSeenByAll), 7u);
  EXPECT_EQ(budget.misses(MissBudget::kSeenByAll), 1u);
  const std::string table = budget.Table();
  EXPECT_NE(table.find("| no source sees them | 25.0 % | 100.0 % | 25.0 % |"), std::string::npos) << table;
  EXPECT_NE(table.find("| all | 100.0 % | 35.0 % | 35.0 % |"), std::string::npos) << table;  // 14 of 40
}

TEST(MissBudget, SamplesLargerTruthsAndSkipsPixelsWithout) {
  // Truth at twice the map's size; map pixel (c, r) reads truth pixel (2c, 2r). One of those has no truth.
  cv::Mat truth(8, 8, CV_32F, cv::Scalar(5.0f));
  truth.at<float>(2, 4) = 0.0f;  // map pixel (2, 1)
  truth.at<float>(3, 4) = 9.0f;  // read by no map pixel: no edge, no count
  const std::vector<float> depth(16, 5.0f);
  MissBudget budget;
  budget.Add(4, 4, depth, depth, truth, truth, truth, 1.0, 10.0);
  EXPECT_EQ(budget.num_valid(), 15u);
  // The missing truth is a jump for its neighbours within 2 pixels: every other map pixel here.
  EXPECT_EQ(budget.pixels(MissBudget::kEdge) + budget.pixels(MissBudget::kSeenByAll), 15u);
  EXPECT_GT(budget.pixels(MissBudget::kEdge), 0u);
  EXPECT_EQ(budget.misses(MissBudget::kEdge) + budget.misses(MissBudget::kSeenByAll), 0u);
  EXPECT_THROW(budget.Add(4, 4, std::vector<float>(15, 5.0f), depth, truth, truth, truth, 1.0, 10.0),
               std::invalid_argument);
  EXPECT_THROW(budget.Add(4, 4, depth, depth, truth, truth, truth, 3.0, 3.0), std::invalid_argument);
}

}  // namespace
}  // namespace mvs
