// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/photometric_filter.h"

#include <gtest/gtest.h>

namespace mvs {
namespace {

TEST(PhotometricFilter, DropsLowConfidencePixels) {
  MatFile depth(4, 2, 1, 3.0f);
  depth.at(1, 3) = 0.0f;  // already invalid: not counted as removed
  MatFile confidence(4, 2, 1, 0.9f);
  confidence.at(0, 1) = 0.1f;
  confidence.at(1, 3) = 0.0f;
  PhotometricFilterOptions options;
  options.min_confidence = {0.5};
  EXPECT_EQ(ApplyPhotometricFilter(confidence, options, &depth), 1u);
  EXPECT_EQ(depth.at(0, 1), 0.0f);
  EXPECT_EQ(depth.at(0, 0), 3.0f);
}

TEST(PhotometricFilter, OneThresholdPerChannel) {
  MatFile depth(2, 1, 1, 1.0f);
  MatFile confidence(2, 1, 2, 0.0f);
  confidence.at(0, 0, 0) = 0.3f;  // coarse ok, flow too low
  confidence.at(0, 0, 1) = 0.05f;
  confidence.at(0, 1, 0) = 0.3f;  // both ok
  confidence.at(0, 1, 1) = 0.15f;
  PhotometricFilterOptions options;
  options.min_confidence = {0.2, 0.1};
  EXPECT_EQ(ApplyPhotometricFilter(confidence, options, &depth), 1u);
  EXPECT_EQ(depth.at(0, 0), 0.0f);
  EXPECT_EQ(depth.at(0, 1), 1.0f);
  MatFile three_channels(2, 1, 3, 1.0f);
  EXPECT_THROW(ApplyPhotometricFilter(three_channels, options, &depth, "c.bin"), std::runtime_error);
  // A 1-channel map with the default two thresholds uses the first (0.2).
  MatFile one_channel(2, 1, 1, 0.15f);
  MatFile depth2(2, 1, 1, 1.0f);
  EXPECT_EQ(ApplyPhotometricFilter(one_channel, PhotometricFilterOptions(), &depth2), 2u);
}

TEST(PhotometricFilter, ReadsALowerResolutionConfidenceAtTheSameImagePoint) {
  MatFile depth(8, 4, 1, 2.0f);
  MatFile confidence(4, 2, 1, 1.0f);
  confidence.at(1, 3) = 0.0f;
  PhotometricFilterOptions options;
  const size_t removed = ApplyPhotometricFilter(confidence, options, &depth);
  // Depth pixel (c, r) reads confidence pixel (round(c / 2), round(r / 2)), clamped: columns 5..7, rows 1..3.
  EXPECT_EQ(removed, 9u);
  EXPECT_EQ(depth.at(1, 5), 0.0f);
  EXPECT_EQ(depth.at(1, 4), 2.0f);
  EXPECT_EQ(depth.at(2, 6), 0.0f);
  EXPECT_EQ(depth.at(0, 6), 2.0f);
}

TEST(PhotometricFilter, ParsesThresholdLists) {
  EXPECT_EQ(ParseConfidenceThresholds("0.2"), std::vector<double>({0.2}));
  EXPECT_EQ(ParseConfidenceThresholds("0.2,0.1"), std::vector<double>({0.2, 0.1}));
  EXPECT_THROW(ParseConfidenceThresholds("0.2,x"), std::runtime_error);
  EXPECT_THROW(ParseConfidenceThresholds(""), std::runtime_error);
  PhotometricFilterOptions options;
  options.min_confidence = {0.0};
  EXPECT_FALSE(options.Enabled());
  options.min_confidence = {-1.0};
  EXPECT_THROW(options.Check(), std::runtime_error);
}

}  // namespace
}  // namespace mvs
