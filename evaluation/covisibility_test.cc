// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/covisibility.h"

#include <gtest/gtest.h>

namespace mvs {
namespace {

// A fronto-parallel wall at depth 5 seen by a reference at the origin and by sources shifted along x; a 64x48
// image with f = 50 puts reference column c at source column c -/+ 10 * shift, so which columns a source sees is
// known exactly.
constexpr int kWidth = 64, kHeight = 48;
constexpr double kWallDepth = 5.0;

DepthView WallView(double x, float depth = kWallDepth) {
  DepthView view;
  view.K << 50, 0, 32, 0, 50, 24, 0, 0, 1;
  view.t = Eigen::Vector3d(-x, 0, 0);
  view.depth = cv::Mat(kHeight, kWidth, CV_32F, cv::Scalar(depth));
  return view;
}

int SeenColumnsInRow(const cv::Mat& mask, int row) { return cv::countNonZero(mask.row(row)); }

TEST(SeenBySources, FrustumOcclusionAndUnion) {
  DepthView reference = WallView(0);
  reference.depth.at<float>(0, 50) = 0;  // no ground truth: never "seen"
  DepthView right = WallView(1.05);      // reference column c -> source column c - 10.5
  // An occluder in front of the wall, which only this source sees, over its columns 20..29.
  right.depth(cv::Rect(20, 0, 10, kHeight)).setTo(3.0f);
  const cv::Mat mask = SeenBySources(reference, {right}, 0.01);
  ASSERT_EQ(mask.type(), CV_8UC1);
  ASSERT_EQ(mask.size(), reference.depth.size());
  for (int c = 0; c < kWidth; ++c) {
    const bool expected = c >= 10 && !(c >= 31 && c <= 39);
    EXPECT_EQ(mask.at<uint8_t>(10, c) != 0, expected) << "column " << c;
  }
  EXPECT_EQ(SeenColumnsInRow(mask, 10), kWidth - 10 - 9);
  EXPECT_EQ(mask.at<uint8_t>(0, 50), 0);

  // A source on the other side sees columns up to 53, which covers everything the first one misses.
  const DepthView left = WallView(-1.05);
  const cv::Mat both = SeenBySources(reference, {right, left}, 0.01);
  EXPECT_EQ(cv::countNonZero(both), kWidth * kHeight - 1);
  const cv::Mat left_only = SeenBySources(reference, {left}, 0.01);
  EXPECT_EQ(SeenColumnsInRow(left_only, 10), 54);
}

TEST(SeenBySources, ToleranceIsRelativeToTheSourceDepth) {
  const DepthView reference = WallView(0);
  EXPECT_EQ(cv::countNonZero(SeenBySources(reference, {WallView(1.05, 5.04f)}, 0.01)), (kWidth - 10) * kHeight);
  EXPECT_EQ(cv::countNonZero(SeenBySources(reference, {WallView(1.05, 5.10f)}, 0.01)), 0);
  EXPECT_EQ(cv::countNonZero(SeenBySources(reference, {WallView(1.05, 5.10f)}, 0.03)), (kWidth - 10) * kHeight);
}

TEST(SeenBySources, RejectsMapsThatAreNotDepth) {
  DepthView reference = WallView(0);
  DepthView source = WallView(1);
  source.depth = cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(5));
  EXPECT_THROW(SeenBySources(reference, {source}, 0.01), std::invalid_argument);
  reference.depth = cv::Mat();
  EXPECT_THROW(SeenBySources(reference, {}, 0.01), std::invalid_argument);
}

TEST(MaskedDepth, ZeroesPixelsOutsideTheMask) {
  const cv::Mat depth(2, 2, CV_32F, cv::Scalar(4.0f));
  cv::Mat mask(2, 2, CV_8UC1, cv::Scalar(0));
  mask.at<uint8_t>(1, 0) = 1;
  const cv::Mat masked = MaskedDepth(depth, mask);
  EXPECT_EQ(masked.at<float>(1, 0), 4.0f);
  EXPECT_EQ(masked.at<float>(0, 0), 0.0f);
  EXPECT_EQ(cv::countNonZero(masked), 1);
  EXPECT_THROW(MaskedDepth(depth, cv::Mat(3, 2, CV_8UC1)), std::invalid_argument);
}

}  // namespace
}  // namespace mvs
