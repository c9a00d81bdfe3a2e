// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/depth_metrics.h"

#include "colmap_plugin/formats/testing/temp_dir.h"
#include "fusion_bridge/testing/plane_scene.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace mvs {
namespace {

namespace fs = std::filesystem;

// 10 x 10 ground truth at depth 10 (one pixel invalid); prediction: 50 exact, 29 at +0.4 %, 10 at -1.5 %, 10
// missing, plus one prediction where the ground truth is invalid.
void MakeKnownMaps(MatFile* predicted, MatFile* ground_truth) {
  *ground_truth = MatFile(10, 10, 1, 10.0f);
  *predicted = MatFile(10, 10, 1, 0.0f);
  int k = 0;
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 10; ++c, ++k) {
      if (k == 99) {
        ground_truth->at(r, c) = 0.0f;
        predicted->at(r, c) = 3.0f;
      } else if (k < 50) {
        predicted->at(r, c) = 10.0f;
      } else if (k < 79) {
        predicted->at(r, c) = 10.04f;
      } else if (k < 89) {
        predicted->at(r, c) = 9.85f;
      }
    }
  }
}

TEST(EvaluateDepthMap, KnownErrors) {
  MatFile predicted, ground_truth;
  MakeKnownMaps(&predicted, &ground_truth);
  DepthEvaluationOptions options;
  options.depth_min = 5.0;
  options.depth_max = 15.0;
  const DepthMetrics m = EvaluateDepthMap(predicted, ground_truth, options);
  EXPECT_EQ(m.num_gt_valid, 99u);
  EXPECT_EQ(m.num_predicted, 89u);
  EXPECT_EQ(m.num_predicted_without_gt, 1u);
  EXPECT_NEAR(m.completeness, 89.0 / 99.0, 1e-12);
  EXPECT_NEAR(m.mean_abs_error, (29 * 0.04 + 10 * 0.15) / 89.0, 1e-5);
  EXPECT_NEAR(m.median_abs_error, 0.0, 1e-6);  // 50 of 89 are exact
  EXPECT_NEAR(m.mean_relative_error, (29 * 0.004 + 10 * 0.015) / 89.0, 1e-6);
  EXPECT_NEAR(m.mean_range_error, (29 * 0.04 + 10 * 0.15) / 89.0 / 10.0, 1e-6);
  ASSERT_EQ(m.accurate_fraction_relative.size(), 3u);  // 0.5 %, 1 %, 2 %
  EXPECT_NEAR(m.accurate_fraction_relative[0], 79.0 / 89.0, 1e-12);
  EXPECT_NEAR(m.accurate_fraction_relative[1], 79.0 / 89.0, 1e-12);
  EXPECT_NEAR(m.accurate_fraction_relative[2], 1.0, 1e-12);
  EXPECT_NEAR(m.recall_relative[0], 79.0 / 99.0, 1e-12);
  EXPECT_NEAR(m.recall_relative[2], 89.0 / 99.0, 1e-12);
  // Range-relative: 0.04 / 10 = 0.4 % and 0.15 / 10 = 1.5 %.
  EXPECT_NEAR(m.accurate_fraction_range[0], 79.0 / 89.0, 1e-12);
  EXPECT_NEAR(m.accurate_fraction_range[2], 1.0, 1e-12);
}

TEST(EvaluateDepthMap, MedianOfAnOddAndEvenCount) {
  MatFile ground_truth(4, 1, 1, 10.0f);
  MatFile predicted(4, 1, 1, 10.0f);
  predicted.at(0, 1) = 11.0f;
  predicted.at(0, 2) = 13.0f;
  predicted.at(0, 3) = 0.0f;  // errors 0, 1, 3
  EXPECT_NEAR(EvaluateDepthMap(predicted, ground_truth).median_abs_error, 1.0, 1e-6);
  predicted.at(0, 3) = 12.0f;  // errors 0, 1, 2, 3
  EXPECT_NEAR(EvaluateDepthMap(predicted, ground_truth).median_abs_error, 1.5, 1e-6);
}

TEST(EvaluateDepthMap, LowerResolutionPredictionReadsTheSameImagePoint) {
  // Ground truth 8 x 4 with depth = 1 + column; a 4 x 2 prediction of pixel (c, r) is image column 2c.
  MatFile ground_truth(8, 4, 1);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 8; ++c) ground_truth.at(r, c) = 1.0f + c;
  }
  MatFile predicted(4, 2, 1);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 4; ++c) predicted.at(r, c) = 1.0f + 2 * c;
  }
  const DepthMetrics m = EvaluateDepthMap(predicted, ground_truth);
  EXPECT_EQ(m.num_gt_valid, 8u);
  EXPECT_EQ(m.num_predicted, 8u);
  EXPECT_NEAR(m.mean_abs_error, 0.0, 1e-7);
}

TEST(EvaluateDepthMap, RejectsMultiChannelMaps) {
  EXPECT_THROW(EvaluateDepthMap(MatFile(2, 2, 3), MatFile(2, 2, 1)), std::runtime_error);
  DepthEvaluationOptions options;
  options.relative_thresholds = {0.0};
  EXPECT_THROW(options.Check(), std::runtime_error);
}

TEST(EvaluateWorkspaceDepthMaps, PoolsViewsAndCountsMissingPredictions) {
  TempDir dir;
  testing::PlaneSceneOptions scene;
  scene.num_views = 3;
  scene.width = 64;
  scene.height = 48;
  scene.focal = 60;
  testing::WritePlaneWorkspace(dir.path(), scene);
  const Workspace workspace(dir.path());
  const std::string gt = dir / "gt";
  for (const View& view : workspace.views()) {
    const std::string predicted = workspace.DepthMapPath(view.name, "photometric");
    MatFile depth = ReadMatFile(predicted);
    WriteMatFile(GroundTruthDepthMapPath(gt, view.name), depth);
    if (view.name == "view_1.png") {
      for (float& d : depth.data()) d *= 1.01f;  // 1 % too far everywhere
      WriteMatFile(predicted, depth);
    }
  }
  fs::remove(workspace.DepthMapPath("view_2.png", "photometric"));

  const WorkspaceDepthEvaluation evaluation = EvaluateWorkspaceDepthMaps(workspace, gt, "photometric");
  ASSERT_EQ(evaluation.views.size(), 3u);
  EXPECT_EQ(evaluation.without_prediction, std::vector<std::string>({"view_2.png"}));
  const DepthMetrics& exact = evaluation.views[0].second;
  EXPECT_NEAR(exact.completeness, 1.0, 1e-12);
  EXPECT_NEAR(exact.mean_abs_error, 0.0, 1e-7);
  const DepthMetrics& far = evaluation.views[1].second;
  EXPECT_NEAR(far.median_relative_error, 0.01, 1e-5);
  EXPECT_NEAR(far.accurate_fraction_relative[2], 1.0, 1e-12);  // within 2 %
  EXPECT_LT(far.accurate_fraction_relative[0], 0.01);          // none within 0.5 %
  // Range-relative errors use the sparse range of the view (x0.75 / x1.25 of its point depths), wider than 0.
  EXPECT_GT(far.median_range_error, 0.0);
  EXPECT_LT(far.median_range_error, far.median_abs_error);
  EXPECT_EQ(evaluation.views[2].second.num_predicted, 0u);
  EXPECT_NEAR(evaluation.overall.completeness, 2.0 / 3.0, 1e-3);
  EXPECT_THROW(EvaluateWorkspaceDepthMaps(workspace, dir / "nogt", "photometric"), std::runtime_error);
}

}  // namespace
}  // namespace mvs
