// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/depth_sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mvs {
namespace {

TEST(DepthSampling, UpsamplingInterpolatesOneSurfaceAndNeverMixesTwo) {
  // Left half a slanted surface near 1.0, right half a wall at 2.0, one invalid pixel.
  MatFile depth(8, 4, 1);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 8; ++c) depth.at(r, c) = c < 4 ? 1.0f + 0.01f * c : 2.0f;
  depth.at(3, 7) = 0.0f;
  const MatFile up = UpsampleDepthMap(depth, 16, 8);
  ASSERT_EQ(up.width(), 16);
  ASSERT_EQ(up.height(), 8);
  // Output pixel 3 is at map x = 1.25 (centres scaled): a quarter of the way from map pixel 1 to 2.
  EXPECT_NEAR(up.at(2, 3), 1.0125f, 1e-5);
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 16; ++c) {
      const float d = up.at(r, c);
      EXPECT_TRUE(d == 0.0f || d < 1.05f || d == 2.0f) << r << "," << c << ": " << d;  // no depth between surfaces
    }
  }
  EXPECT_EQ(up.at(7, 15), 0.0f);  // the invalid pixel stays invalid
  EXPECT_EQ(up.at(0, 15), 2.0f);
}

// A map computed on an image shrunk by area averaging (cv::resize's INTER_AREA, as the network's and the sweeps'
// images are) goes back to the image's size onto the content it was computed from: a ramp that holds each shrunk
// pixel's own image coordinate, 2c + 0.5, comes back as every image pixel's column; a step between image columns
// 9 and 10 comes back between them.
TEST(DepthSampling, ResamplingBackToTheImagesSizeLandsOnTheShrunkContent) {
  MatFile ramp(10, 3, 1), step(10, 3, 1);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 10; ++c) {
      ramp.at(r, c) = 100.0f + 2 * c + 0.5f;
      step.at(r, c) = 2 * c + 1 <= 9 ? 1.0f : 2.0f;  // shrunk pixel c covers image columns 2c, 2c + 1
    }
  }
  const MatFile up = UpsampleDepthMap(ramp, 20, 6);
  for (int c = 1; c < 19; ++c) EXPECT_NEAR(up.at(2, c), 100.0f + c, 1e-4) << c;
  const MatFile nearest = ResizeNearest(step, 20, 6);
  for (int c = 0; c < 20; ++c) EXPECT_EQ(nearest.at(4, c), c <= 9 ? 1.0f : 2.0f) << c;
}

// The sampler's own floor and round give the library's integers, at the halves and next to them too, where a
// rounding of x + 0.5 would go wrong (0.49999999999999994 + 0.5 is 1 in doubles).
TEST(DepthSampling, IntegerRoundingMatchesTheLibrary) {
  using depth_sampling_internal::FloorToInt;
  using depth_sampling_internal::RoundHalfAwayFromZero;
  std::vector<double> xs = {-0.49999999999999994, -0.25, -0.0, 0.0, 0.49999999999999994, 0.5, 1.5, 2.5, 3.0, 1e6 + 0.5};
  for (double k = -0.5; k < 40; k += 0.5) {
    xs.push_back(k);
    xs.push_back(std::nextafter(k, -1e9));
    xs.push_back(std::nextafter(k, 1e9));
  }
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-0.5, 3000.0);
  for (int i = 0; i < 100000; ++i) xs.push_back(uniform(random));
  for (const double x : xs) {
    EXPECT_EQ(FloorToInt(x), static_cast<int>(std::floor(x))) << x;
    EXPECT_EQ(RoundHalfAwayFromZero(x), static_cast<int>(std::lround(x))) << x;
  }
}

// Off the bilinear case (an invalid neighbour) the nearest pixel is taken, halves rounding away from zero.
TEST(DepthSampling, NearestPixelWhereANeighbourIsInvalid) {
  MatFile depth(4, 1, 1);
  for (int c = 0; c < 4; ++c) depth.at(0, c) = 1.0f + c;
  EXPECT_EQ(SampleDepth(depth, 1.5, 0.0), 3.0);  // one row: no four neighbours; x = 1.5 rounds to 2
  EXPECT_EQ(SampleDepth(depth, 1.49, 0.0), 2.0);
  EXPECT_EQ(SampleDepth(depth, -0.4, 0.0), 1.0);  // inside the first pixel's half
  EXPECT_EQ(SampleDepth(depth, -0.5, 0.0), 0.0);  // outside the map
  EXPECT_EQ(SampleDepth(depth, 3.49, 0.0), 4.0);
  EXPECT_EQ(SampleDepth(depth, 3.5, 0.0), 0.0);
}

TEST(DepthSampling, NearestResizeKeepsEveryChannel) {
  MatFile confidence(2, 1, 2);
  confidence.at(0, 0, 0) = 0.1f;
  confidence.at(0, 1, 0) = 0.9f;
  confidence.at(0, 0, 1) = 0.3f;
  confidence.at(0, 1, 1) = 0.7f;
  const MatFile big = ResizeNearest(confidence, 4, 2);
  ASSERT_EQ(big.channels(), 2);
  EXPECT_EQ(big.at(1, 1, 0), 0.1f);
  EXPECT_EQ(big.at(1, 2, 0), 0.9f);
  EXPECT_EQ(big.at(0, 3, 1), 0.7f);
  EXPECT_THROW(ResizeNearest(confidence, 0, 2), std::invalid_argument);
}

}  // namespace
}  // namespace mvs
