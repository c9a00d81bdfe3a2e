// SPDX-License-Identifier: BSD-3-Clause
// The evaluation behind evaluate_network, called as a library: its options' checks and schedule, the rows of
// one iteration, the tables' text as the sum of the sets', the real pairs' thresholds, and the resampling that
// brings every map to the final grid. (The tables' numbers and the dump: colmap_plugin/commands/
// evaluate_network_test.cc.)
#include "pointmvsnet/training/network_evaluation.h"

#include "colmap_plugin/formats/testing/temp_dir.h"
#include "pointmvsnet/training/testing/real_sample_folder.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace mvs {
namespace {

const std::string kShippedWeights = std::string(MVS_SOURCE_ROOT) + "/weights/point_mvsnet.weights";

// One small synthetic validation view, no real data.
EvaluateNetworkOptions SmallOptions() {
  EvaluateNetworkOptions options;
  options.weights_path = kShippedWeights;
  options.num_samples = 1;
  options.split = "validation";
  options.image_width = 128;
  options.image_height = 64;
  options.tum_path = "";
  return options;
}

std::string ErrorOf(const EvaluateNetworkOptions& options) {
  try {
    options.Check();
    options.Schedule();
  } catch (const std::exception& error) {
    return error.what();
  }
  return "";
}

TEST(NetworkEvaluation, OptionsNameTheCommandLineOptionTheyReject) {
  EXPECT_EQ(ErrorOf(SmallOptions()), "");
  auto with = [](auto change) {
    EvaluateNetworkOptions options = SmallOptions();
    change(&options);
    return ErrorOf(options);
  };
  EXPECT_NE(with([](EvaluateNetworkOptions* o) { o->num_views = 1; }).find("--Evaluate.num_views"), std::string::npos);
  EXPECT_NE(with([](EvaluateNetworkOptions* o) { o->split = "train"; }).find("--Evaluate.split"), std::string::npos);
  EXPECT_NE(with([](EvaluateNetworkOptions* o) { o->image_width = 100; }).find("multiples of 8"), std::string::npos);
  EXPECT_NE(with([](EvaluateNetworkOptions* o) {
              o->coarse_max_image_size = 32;
            }).find("--Evaluate.coarse_max_image_size must be -1 or >= 64"),
            std::string::npos);
  EXPECT_NE(with([](EvaluateNetworkOptions* o) { o->drop_worst_sources = -2; }).find("--Evaluate.drop_worst_sources"),
            std::string::npos);
  EXPECT_NE(
      with([](EvaluateNetworkOptions* o) { o->tum_multiview_sources = 0; }).find("--Evaluate.tum_multiview_sources"),
      std::string::npos);
  EXPECT_NE(with([](EvaluateNetworkOptions* o) { o->depth_spacing = "log"; }).find("--Evaluate.depth_spacing: "),
            std::string::npos);
  EXPECT_NE(
      with([](EvaluateNetworkOptions* o) { o->flow_scales = "0.125,half"; }).find("'half' in --Evaluate.flow_scales"),
      std::string::npos);
  EvaluateNetworkOptions missing = SmallOptions();
  missing.weights_path = kShippedWeights + ".missing";
  EXPECT_THROW(missing.Check(), std::runtime_error);
  EXPECT_THROW(EvaluateNetwork(missing), std::runtime_error);

  EvaluateNetworkOptions inverse = SmallOptions();
  inverse.depth_spacing = "inverse";
  inverse.flow_scales = "0.125,0.25";
  inverse.flow_step_fractions = "1,0.5";
  const NetworkConfig schedule = inverse.Schedule();
  EXPECT_EQ(schedule.depth_spacing, DepthSpacing::kInverse);
  EXPECT_EQ(schedule.num_depth_planes, 48);
  EXPECT_EQ(schedule.flow_scales, (std::vector<double>{0.125, 0.25}));
  EXPECT_EQ(schedule.flow_step_fractions, (std::vector<double>{1, 0.5}));
}

TEST(NetworkEvaluation, ResamplesMapsByNearestNeighbour) {
  // 2x2 -> 4x2: each column twice; 4x2 -> 2x1: pixel c of the result takes input pixel (2c + 1, 1), whose area
  // holds the centre of the result's pixel.
  EXPECT_EQ(ResampleNearest({1, 2, 3, 4}, 2, 2, 4, 2), (std::vector<float>{1, 1, 2, 2, 3, 3, 4, 4}));
  EXPECT_EQ(ResampleNearest({1, 2, 3, 4, 5, 6, 7, 8}, 4, 2, 2, 1), (std::vector<float>{6, 8}));
  EXPECT_EQ(ResampleNearest({5}, 1, 1, 3, 2), (std::vector<float>(6, 5.0f)));
}

TEST(NetworkEvaluation, NothingToScoreGivesNoTables) {
  EvaluateNetworkOptions options = SmallOptions();
  options.num_samples = 0;
  const NetworkEvaluation evaluation = EvaluateNetwork(options);
  EXPECT_TRUE(evaluation.sets.empty());
  EXPECT_TRUE(evaluation.markdown.empty());
}

TEST(NetworkEvaluation, RowsOfEachIterationTheSweepAndTheFilteredMaps) {
  EvaluateNetworkOptions options = SmallOptions();
  options.flow_scales = "0.125,0.25";  // two iterations: the last at 1/4
  options.flow_step_fractions = "1,0.75";
  options.refinement_variants = {"min_ncc=0.5,drop_unconfirmed=0"};
  const NetworkEvaluation evaluation = EvaluateNetwork(options);
  ASSERT_EQ(evaluation.sets.size(), 1u);
  const EvaluatedSet& set = evaluation.sets[0];
  EXPECT_EQ(set.title, "Synthetic validation scenes");
  EXPECT_EQ(set.num_views, 1);
  EXPECT_EQ(evaluation.markdown, set.markdown);
  EXPECT_EQ(set.markdown.rfind("### Synthetic validation scenes\n\n1 held-out synthetic views (validation split", 0),
            0u)
      << set.markdown;
  EXPECT_NE(set.markdown.find("### Synthetic validation scenes, where flow_2 misses"), std::string::npos);
  EXPECT_EQ(set.drop_worst_sources, 1);  // as the shipped weights were trained
  EXPECT_GT(set.seen_by_some_share, 0.3);
  EXPECT_LE(set.seen_by_some_share, 1.0);
  EXPECT_LE(set.seen_by_all_share, set.seen_by_some_share);

  const std::vector<std::string> names = {"coarse",
                                          "flow_1",
                                          "flow_2",
                                          "plane sweep NCC",
                                          "flow_2, filtered",
                                          "plane sweep NCC, filtered",
                                          "flow_2, NCC-refined",
                                          "flow_2, NCC-refined (min_ncc=0.5,drop_unconfirmed=0)"};
  ASSERT_EQ(set.methods.size(), names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    const EvaluatedMethod& method = set.methods[i];
    EXPECT_EQ(method.name, names[i]);
    EXPECT_EQ(method.views, 1) << method.name;
    EXPECT_GT(method.seconds, 0.0) << method.name;
    const DepthMetrics& valid = method.Metrics(EvaluatedPixels::kValid);
    EXPECT_EQ(valid.relative_thresholds, (std::vector<double>{0.005, 0.01, 0.02})) << method.name;
    // The seen pixels are a subset of the valid ones, those every source sees of those some source sees.
    EXPECT_LE(method.Metrics(EvaluatedPixels::kSeenBySome).num_gt_valid, valid.num_gt_valid) << method.name;
    EXPECT_LE(method.Metrics(EvaluatedPixels::kSeenByAll).num_gt_valid,
              method.Metrics(EvaluatedPixels::kSeenBySome).num_gt_valid)
        << method.name;
  }
  // The network's own grids: 1/8, 1/8, 1/4; the sweep's and the filtered maps at the last iteration's.
  EXPECT_EQ(set.methods[0].width, 16);
  EXPECT_EQ(set.methods[1].width, 16);
  EXPECT_EQ(set.methods[2].width, 32);
  EXPECT_EQ(set.methods[2].height, 16);
  for (size_t i = 3; i < names.size(); ++i) EXPECT_EQ(set.methods[i].width, 32) << names[i];
  // The network answers every pixel; the filter removes some of its answers, never adds any.
  EXPECT_DOUBLE_EQ(set.methods[2].Metrics(EvaluatedPixels::kValid).completeness, 1.0);
  EXPECT_LE(set.methods[4].Metrics(EvaluatedPixels::kValid).completeness, 1.0);
  EXPECT_LE(set.methods[5].Metrics(EvaluatedPixels::kValid).completeness,
            set.methods[3].Metrics(EvaluatedPixels::kValid).completeness);
  // The refinement moves depths and drops those it finds no NCC peak for; told to keep them, it removes none.
  EXPECT_LT(set.methods[6].Metrics(EvaluatedPixels::kValid).completeness, 1.0);
  EXPECT_GT(set.methods[6].Metrics(EvaluatedPixels::kValid).completeness, 0.3);
  EXPECT_DOUBLE_EQ(set.methods[7].Metrics(EvaluatedPixels::kValid).completeness, 1.0);
  EXPECT_NE(set.markdown.find("| flow_2, NCC-refined (min_ncc=0.5,drop_unconfirmed=0) |"), std::string::npos);
  options.refinement_variants = {"min_nc=0.5"};
  EXPECT_THROW(EvaluateNetwork(options), std::invalid_argument);
}

TEST(NetworkEvaluation, RealPairsAreScoredAtTheCoarserThresholds) {
  TempDir dir;
  const std::string root = dir / "tum";
  WriteRealSampleFolder(root + "/rgbd_000", RenderedFacadeSample(128, 64, 2, 11), 0, 1);
  EvaluateNetworkOptions options = SmallOptions();
  options.num_samples = 0;
  options.tum_path = root;
  options.tum_pairs = 1;
  options.tum_max_image_size = 128;
  options.tum_multiview_views = 0;
  options.tum_register_poses = false;
  options.flow_scales = "0.125";
  options.flow_step_fractions = "1";
  const NetworkEvaluation evaluation = EvaluateNetwork(options);
  ASSERT_EQ(evaluation.sets.size(), 1u);
  const EvaluatedSet& set = evaluation.sets[0];
  EXPECT_EQ(set.title, "TUM RGB-D pairs (real images)");
  EXPECT_EQ(set.num_views, 1);
  ASSERT_EQ(set.methods.size(), 6u);  // coarse, flow_1, sweep, both filtered, flow_1 refined
  EXPECT_EQ(set.methods[0].Metrics(EvaluatedPixels::kValid).relative_thresholds,
            (std::vector<double>{0.01, 0.02, 0.05, 0.1, 0.25}));
  EXPECT_NE(set.markdown.find("Source poses as given"), std::string::npos) << set.markdown;
  EXPECT_NE(set.markdown.find("### TUM RGB-D pairs, pixels the source sees"), std::string::npos);
  EXPECT_GT(set.seen_by_some_share, 0.3);
  // A multi-view table needs scenes of three frames: one pair has none.
  options.tum_multiview_views = -1;
  EXPECT_THROW(EvaluateNetwork(options), std::runtime_error);
}

}  // namespace
}  // namespace mvs
