// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/cloud_evaluation.h"

#include "colmap_plugin/formats/ply.h"
#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

namespace mvs {
namespace {

class CloudEvaluation : public ::testing::Test {
 protected:
  void SetUp() override {
    // Ground truth: 11 points 0.1 apart on a line; the reconstruction: the same, 0.03 off, and one far point.
    PlyData truth, cloud;
    for (int i = 0; i <= 10; ++i) {
      truth.vertices.emplace_back(0.1f * i, 0, 0);
      cloud.vertices.emplace_back(0.1f * i, 0.03f, 0);
    }
    cloud.vertices.emplace_back(5, 5, 5);
    WritePly(truth_, truth);
    WritePly(cloud_, cloud);
    std::ofstream(info_) << "# a scene\nscene_kind object_ring\nextent 10\n";
    o_.input_path = cloud_;
    o_.gt_cloud_path = truth_;
  }
  TempDir dir_;
  const std::string truth_ = dir_ / "truth.ply", cloud_ = dir_ / "cloud.ply", info_ = dir_ / "scene_info.txt";
  CloudEvaluationOptions o_;
};

TEST_F(CloudEvaluation, AShareOfTheExtentIsTheThreshold) {
  o_.threshold_share_of_extent = 0.005;  // 0.05 of the extent 10: the 0.03 offset is within
  o_.scene_info_path = info_;
  EXPECT_DOUBLE_EQ(o_.Threshold(), 0.05);
  const CloudMetrics within = EvaluateCloudFiles(o_);
  EXPECT_NEAR(within.precision, 11.0 / 12, 1e-9);
  EXPECT_NEAR(within.recall, 1.0, 1e-9);
  o_.threshold_share_of_extent = 0.002;  // 0.02: outside
  EXPECT_NEAR(EvaluateCloudFiles(o_).precision, 0.0, 1e-9);
  EXPECT_EQ(CloudMetricsLine(within), "points 12 precision 91.7 recall 100.0 F-score 95.7");
  EXPECT_NE(CloudMetricsReport(within, o_).find("precision              91.67 %"), std::string::npos)
      << CloudMetricsReport(within, o_);
}

TEST_F(CloudEvaluation, TheThresholdIsGivenOnceAndTheExtentMustBeThere) {
  o_.threshold = 0.05;
  o_.threshold_share_of_extent = 0.005;
  o_.scene_info_path = info_;
  EXPECT_THROW(EvaluateCloudFiles(o_), std::invalid_argument);  // both
  o_.threshold = 0;
  o_.threshold_share_of_extent = 0;
  EXPECT_THROW(EvaluateCloudFiles(o_), std::invalid_argument);  // neither
  o_.threshold_share_of_extent = 0.005;
  o_.scene_info_path = dir_ / "missing.txt";
  EXPECT_THROW(EvaluateCloudFiles(o_), std::runtime_error);
  std::ofstream(info_) << "scene_kind object_ring\n";
  o_.scene_info_path = info_;
  try {
    EvaluateCloudFiles(o_);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("no 'extent' line"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace mvs
