// SPDX-License-Identifier: BSD-3-Clause
// The training log round-trips through its CSV, rejects foreign files, and plots to a PNG.
#include "pointmvsnet/training/training_log.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <limits>

namespace mvs {
namespace {

TEST(TrainingLog, AppendsReadsAndPlots) {
  TempDir dir;
  const std::string path = dir.path() + "/log.csv";
  for (int i = 0; i < 5; ++i) {
    TrainingLogRow row;
    row.phase = i % 2 ? "validation" : "train";
    row.step = 10 * i;
    row.epoch = i / 2;
    row.learning_rate = 5e-4;
    row.loss = 4.0 / (i + 1);
    row.loss_coarse = 5.0 / (i + 1);
    row.loss_flow1 = i < 2 ? std::numeric_limits<double>::quiet_NaN() : 3.0;
    row.loss_flow2 = row.loss_flow1;
    row.within_1 = 0.1 * i;
    AppendTrainingLog(path, row);
  }
  const std::vector<TrainingLogRow> rows = ReadTrainingLog(path);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[3].phase, "validation");
  EXPECT_EQ(rows[3].step, 30);
  EXPECT_NEAR(rows[3].loss, 1.0, 1e-9);
  EXPECT_TRUE(std::isnan(rows[1].loss_flow1));
  EXPECT_NEAR(rows[4].within_1, 0.4, 1e-9);

  const std::string png = dir.path() + "/curve.png";
  PlotTrainingCurve(rows, png);
  const cv::Mat image = cv::imread(png);
  ASSERT_FALSE(image.empty());
  EXPECT_GT(image.cols, 800);
  EXPECT_LT(cv::mean(image)[0], 254.9);  // something was drawn

  std::ofstream(dir.path() + "/bad.csv") << "a,b\n1,2\n";
  EXPECT_THROW(ReadTrainingLog(dir.path() + "/bad.csv"), std::runtime_error);
  EXPECT_THROW(PlotTrainingCurve({}, png), std::invalid_argument);
}

TEST(TrainingLog, ReadsLogsWithoutTheThirdFlowColumnAndRefusesToAppendToThem) {
  TempDir dir;
  const std::string path = dir.path() + "/old.csv";
  std::ofstream(path) << "phase,step,epoch,hours,learning_rate,seconds_per_step,loss,loss_coarse,loss_flow1,"
                         "loss_flow2,range_error,within_0.5pct,within_1pct,within_2pct\n"
                         "validation,200,0,0.1,0.0005,nan,8.0,4.7,nan,12.9,0.1,0.02,0.04,0.08\n";
  const std::vector<TrainingLogRow> rows = ReadTrainingLog(path);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(rows[0].loss_flow2, 12.9, 1e-9);
  EXPECT_TRUE(std::isnan(rows[0].loss_flow3));
  EXPECT_NEAR(rows[0].range_error, 0.1, 1e-9);
  EXPECT_NEAR(rows[0].within_2, 0.08, 1e-9);
  TrainingLogRow row;
  row.phase = "train";
  const std::string error = ErrorOf([&] { AppendTrainingLog(path, row); });
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("header"), std::string::npos) << error;
  EXPECT_EQ(ReadTrainingLog(path).size(), 1u);  // unchanged
}

}  // namespace
}  // namespace mvs
