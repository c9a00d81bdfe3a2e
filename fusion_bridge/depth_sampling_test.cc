// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/depth_sampling.h"

#include <gtest/gtest.h>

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
