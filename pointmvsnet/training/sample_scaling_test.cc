// SPDX-License-Identifier: BSD-3-Clause
// Samples scaled as inference scales images: sizes by the network's rule, intrinsics with them, labels nearest; a
// sample already at its size is left bit for bit as it is.
#include "pointmvsnet/training/sample_scaling.h"

#include <gtest/gtest.h>

namespace mvs {
namespace {

TEST(SampleScaling, ViewsIntrinsicsAndLabelsFollowTheNetworkSize) {
  TrainingSample sample;
  sample.reference.image = cv::Mat(120, 160, CV_8UC3, cv::Scalar(10, 20, 30));
  sample.reference.K << 140, 0, 80, 0, 141, 60, 0, 0, 1;
  sample.sources.push_back(sample.reference);
  sample.depth = cv::Mat(120, 160, CV_32F, cv::Scalar(0));
  sample.depth(cv::Rect(0, 0, 80, 120)).setTo(4.0f);

  TrainingSample same = sample;
  ScaleSampleToNetworkSize(&same, 200);  // no side above 200: nothing changes
  EXPECT_EQ(same.reference.image.data, sample.reference.image.data);

  ScaleSampleToNetworkSize(&sample, 80);
  const cv::Size expected = NetworkImageSize(160, 120, 80);
  ASSERT_EQ(expected, cv::Size(80, 64));  // 60 rounds to the nearest multiple of 8
  for (const InputView* view : {&sample.reference, &sample.sources[0]}) {
    EXPECT_EQ(view->image.size(), expected);
    EXPECT_DOUBLE_EQ(view->K(0, 0), 140.0 * expected.width / 160);
    EXPECT_DOUBLE_EQ(view->K(1, 2), 60.0 * expected.height / 120);
  }
  ASSERT_EQ(sample.depth.size(), expected);
  EXPECT_FLOAT_EQ(sample.depth.at<float>(5, expected.width / 2 - 1), 4.0f);
  EXPECT_FLOAT_EQ(sample.depth.at<float>(5, expected.width / 2), 0.0f);
}

}  // namespace
}  // namespace mvs
