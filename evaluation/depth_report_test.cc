// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/depth_report.h"

#include <gtest/gtest.h>

#include <string>

namespace mvs {
namespace {

WorkspaceDepthEvaluation TwoViews() {
  DepthMetrics m;
  m.num_gt_valid = 1000;
  m.num_predicted = 400;
  m.completeness = 0.4;
  m.accurate_fraction_relative = {0.25, 0.5, 0.75};
  m.accurate_fraction_range = {0.1, 0.2, 0.3};
  WorkspaceDepthEvaluation result;
  result.views = {{"a.png", m}, {"b.png", m}};
  result.overall = m;
  result.overall.num_gt_valid = 2000;
  result.overall.num_predicted = 800;
  result.without_prediction = {"c.png"};
  return result;
}

TEST(DepthReport, PoolsWholeCountsAndNamesWhatWasMissing) {
  DepthEvaluationOptions options;
  options.relative_thresholds = {0.01, 0.02, 0.05};
  const std::string report = WorkspaceDepthReport(TwoViews(), options, "geometric", /*per_view=*/true);
  EXPECT_NE(report.find("a.png "), std::string::npos) << report;
  EXPECT_NE(report.find("ALL (2 views)"), std::string::npos) << report;
  // 800 predicted pixels: 200, 400 and 600 within.
  EXPECT_NE(report.find("ALL counts: ground truth 2000, predicted 800, within 0.01: 200 0.02: 400 0.05: 600\n"),
            std::string::npos)
      << report;
  EXPECT_NE(report.find("1 view(s) have ground truth but no geometric depth map (scored as empty), e.g. c.png"),
            std::string::npos)
      << report;
  EXPECT_EQ(WorkspaceDepthReport(TwoViews(), options, "geometric", /*per_view=*/false).find("a.png "),
            std::string::npos);
}

}  // namespace
}  // namespace mvs
