// SPDX-License-Identifier: BSD-3-Clause
// The statistics adaptation of a workspace: parameters bit for bit the base's, statistics moved, the file reused while
// its record matches and recomputed, with the reason, when the base weights, the views or the file itself change.
#include "pointmvsnet/training/statistics_adaptation.h"

#include "colmap_plugin/formats/testing/temp_dir.h"
#include "fusion_bridge/testing/plane_scene.h"
#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/weights_file_format.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

namespace mvs {
namespace {

// name -> the tensor's bytes in the file.
std::map<std::string, std::string> TensorBytes(const std::string& path) {
  const std::string bytes = ReadFileBytes(path);
  std::map<std::string, std::string> tensors;
  for (const WeightsTensorRecord& record : ParseWeightsFile(bytes, path).tensors)
    tensors[record.name] = bytes.substr(record.data_offset, record.data_bytes);
  return tensors;
}

class StatisticsAdaptation : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::PlaneSceneOptions scene;
    scene.num_views = 4;
    workspace_ = dir_.path() + "/dense";
    testing::WritePlaneWorkspace(workspace_, scene);
    base_ = dir_.path() + "/base.weights";
    WriteRandomWeights(base_, 3);
    options_.base_weights_path = base_;
    options_.num_depth_planes = 16;
    options_.num_iterations = 2;
    options_.max_views = 3;
    options_.num_threads = 2;
  }
  static void WriteRandomWeights(const std::string& path, uint64_t seed) {
    DepthEstimatorOptions estimator;
    estimator.network.num_depth_planes = 16;
    DepthEstimator::CreateRandom(estimator, seed)->SaveWeights(path);
  }
  TempDir dir_;
  std::string workspace_, base_;
  StatisticsAdaptationOptions options_;
};

TEST_F(StatisticsAdaptation, MovesOnlyTheStatisticsAndIsReusedWhileItsRecordMatches) {
  const StatisticsAdaptationResult first = AdaptStatisticsToWorkspace(workspace_, options_);
  EXPECT_FALSE(first.reused);
  EXPECT_EQ(first.why_computed, "none yet");
  EXPECT_EQ(first.num_views, 3u);
  EXPECT_EQ(first.weights_path, workspace_ + "/stereo/point_mvsnet.adapted.weights");
  const std::map<std::string, std::string> base = TensorBytes(base_), adapted = TensorBytes(first.weights_path);
  ASSERT_EQ(base.size(), adapted.size());
  int statistics = 0, moved = 0;
  for (const auto& [name, bytes] : base) {
    ASSERT_TRUE(adapted.count(name)) << name;
    if (name.find("running_") == std::string::npos && name.find("num_batches") == std::string::npos) {
      EXPECT_EQ(bytes, adapted.at(name)) << name << " changed";
      continue;
    }
    if (name.find("running_mean") == std::string::npos) continue;
    ++statistics;
    moved += bytes != adapted.at(name);
  }
  EXPECT_GT(statistics, 10);
  EXPECT_EQ(moved, statistics);  // every layer saw the workspace's images
  // The adapted file is a weights file inference loads.
  DepthEstimatorOptions estimator;
  estimator.network.num_depth_planes = 16;
  estimator.network.UseTestSchedule(2);
  EXPECT_NO_THROW(DepthEstimator::Create(estimator, first.weights_path));

  const std::string written = ReadFileBytes(first.weights_path);
  const StatisticsAdaptationResult again = AdaptStatisticsToWorkspace(workspace_, options_);
  EXPECT_TRUE(again.reused);
  EXPECT_EQ(ReadFileBytes(first.weights_path), written);
}

TEST_F(StatisticsAdaptation, RecomputesWhenTheBaseTheViewsOrTheFileChange) {
  AdaptStatisticsToWorkspace(workspace_, options_);
  const std::string path = AdaptedWeightsPath(workspace_);
  const std::string first = ReadFileBytes(path);

  StatisticsAdaptationOptions ranges = options_;
  ranges.samples.plan.depth_range.depth_min = 1.0;
  const StatisticsAdaptationResult by_range = AdaptStatisticsToWorkspace(workspace_, ranges);
  EXPECT_FALSE(by_range.reused);
  EXPECT_NE(by_range.why_computed.find("depth ranges changed"), std::string::npos) << by_range.why_computed;
  EXPECT_NE(ReadFileBytes(path), first);

  WriteRandomWeights(base_, 4);
  const StatisticsAdaptationResult by_base = AdaptStatisticsToWorkspace(workspace_, ranges);
  EXPECT_FALSE(by_base.reused);
  EXPECT_EQ(by_base.why_computed, "the base weights changed");

  const std::string whole = ReadFileBytes(path);
  WriteFileBytes(path, whole.substr(0, whole.size() / 2));  // a truncated file is not reused
  const StatisticsAdaptationResult by_damage = AdaptStatisticsToWorkspace(workspace_, ranges);
  EXPECT_FALSE(by_damage.reused);
  EXPECT_NE(by_damage.why_computed.find(path), std::string::npos) << by_damage.why_computed;
  EXPECT_EQ(ReadFileBytes(path), whole);  // the same inputs, the same statistics
}

// A pass over crops of the views moves the statistics too, to other values than the whole views'; the crop is part of
// the record, so a file made without it is not reused.
TEST_F(StatisticsAdaptation, CropsOfTheViewsAreARecordedSetting) {
  AdaptStatisticsToWorkspace(workspace_, options_);
  const std::map<std::string, std::string> whole = TensorBytes(AdaptedWeightsPath(workspace_));
  StatisticsAdaptationOptions cropped = options_;
  cropped.crop_share = 0.5;
  const StatisticsAdaptationResult result = AdaptStatisticsToWorkspace(workspace_, cropped);
  EXPECT_FALSE(result.reused);
  EXPECT_NE(result.why_computed.find("the schedule changed"), std::string::npos) << result.why_computed;
  EXPECT_NE(result.why_computed.find("crop_share=0.5"), std::string::npos) << result.why_computed;
  const std::map<std::string, std::string> crops = TensorBytes(AdaptedWeightsPath(workspace_)),
                                           base = TensorBytes(base_);
  int moved = 0, differing = 0;
  for (const auto& [name, bytes] : crops) {
    if (name.find("running_mean") == std::string::npos) continue;
    moved += bytes != base.at(name);
    differing += bytes != whole.at(name);
  }
  EXPECT_GT(moved, 10);
  EXPECT_GT(differing, 10);
  cropped.crop_share = 0.05;
  EXPECT_THROW(AdaptStatisticsToWorkspace(workspace_, cropped), std::invalid_argument);
}

TEST_F(StatisticsAdaptation, BadInputIsNamed) {
  StatisticsAdaptationOptions missing = options_;
  missing.base_weights_path = dir_.path() + "/nope.weights";
  const std::string error = ErrorOf([&] { AdaptStatisticsToWorkspace(workspace_, missing); });
  EXPECT_NE(error.find("nope.weights"), std::string::npos) << error;
  StatisticsAdaptationOptions views = options_;
  views.max_views = 0;
  EXPECT_THROW(AdaptStatisticsToWorkspace(workspace_, views), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(AdaptedWeightsPath(workspace_)));
}

}  // namespace
}  // namespace mvs
