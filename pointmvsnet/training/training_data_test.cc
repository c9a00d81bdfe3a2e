// SPDX-License-Identifier: BSD-3-Clause
// Training samples: determinism, split separation (seeds and photos), source choice by the geometric score.
#include "pointmvsnet/training/training_data.h"

#include "pointmvsnet/synthetic/renderer.h"
#include "pointmvsnet/synthetic/texture_library.h"

#include <gtest/gtest.h>

#include <set>

namespace mvs {
namespace {

TrainingDataOptions SmallOptions() {
  TrainingDataOptions options;
  options.width = 64;
  options.height = 48;
  options.ring_views = 12;
  options.path_views = 16;
  options.samples_per_scene = 2;
  options.num_textures = 3;
  options.supersampling = 1;
  return options;
}

std::shared_ptr<const TextureLibrary> Library() {
  static const auto library = std::make_shared<const TextureLibrary>();
  return library;
}

TEST(TrainingData, SceneSeedsOfSplitsNeverMeet) {
  std::set<uint64_t> seen;
  for (DataSplit split : {DataSplit::kTrain, DataSplit::kValidation, DataSplit::kTest})
    for (uint64_t base : {0u, 1u, 7u})
      for (int64_t index : {0, 1, 2, 100000}) EXPECT_TRUE(seen.insert(SceneSeed(split, base, index)).second);
  EXPECT_THROW(SceneSeed(DataSplit::kTrain, uint64_t{1} << 24, 0), std::invalid_argument);
  EXPECT_EQ(DataSplitFromName(DataSplitName(DataSplit::kValidation)), DataSplit::kValidation);
  EXPECT_THROW(DataSplitFromName("dev"), std::invalid_argument);
}

TEST(TrainingData, SamplesAreDeterministicWithGroundTruthAndRankedSources) {
  TrainingSampleGenerator a(SmallOptions(), DataSplit::kTrain, 3, Library());
  TrainingSampleGenerator b(SmallOptions(), DataSplit::kTrain, 3, Library());
  for (int64_t index : {0, 1, 2}) {  // 0 and 1 share a scene; 2 is the next kind
    SampleInfo info;
    const TrainingSample s = a.Sample(index, &info);
    const TrainingSample t = b.Sample(index);
    ASSERT_EQ(s.sources.size(), 2u);
    EXPECT_EQ(cv::norm(s.reference.image, t.reference.image, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(s.depth, t.depth, cv::NORM_INF), 0.0);
    EXPECT_EQ(s.reference.image.size(), cv::Size(64, 48));
    EXPECT_EQ(s.depth.size(), cv::Size(64, 48));
    EXPECT_GE(info.valid_fraction, 0.5);
    for (size_t i = 0; i < info.sources.size(); ++i) {
      EXPECT_NE(info.sources[i], info.reference);
      EXPECT_GT(info.source_scores[i], 0.0);
      if (i > 0) EXPECT_GE(info.source_scores[i - 1], info.source_scores[i]);
    }
    // COLMAP's widened percentile range holds nearly all of the ground truth.
    int inside = 0, valid = 0;
    for (int r = 0; r < s.depth.rows; ++r)
      for (int c = 0; c < s.depth.cols; ++c) {
        const float d = s.depth.at<float>(r, c);
        if (d <= 0) continue;
        ++valid;
        if (d >= s.depth_min && d <= s.depth_max) ++inside;
      }
    EXPECT_GE(inside, 0.98 * valid);
    EXPECT_GT(s.depth_min, 0.0);
    EXPECT_EQ(info.kind, index < 2 ? "object_ring" : "room");

    // Each source's ground truth comes with it, in its camera's pixel convention: the sources (chosen for
    // what they see) see most of the reference's surface, and depths 10 % off see none of it.
    ASSERT_EQ(s.source_depths.size(), s.sources.size());
    std::vector<DepthView> sources, scaled;
    for (size_t i = 0; i < s.sources.size(); ++i) {
      EXPECT_EQ(s.source_depths[i].size(), cv::Size(64, 48));
      sources.push_back(ToDepthView(s.sources[i], s.source_depths[i]));
      scaled.push_back(ToDepthView(s.sources[i], s.source_depths[i] * 1.1));
    }
    const DepthView reference = ToDepthView(s.reference, s.depth);
    EXPECT_GT(cv::countNonZero(SeenBySources(reference, sources, 0.01)), 0.5 * valid);
    EXPECT_LT(cv::countNonZero(SeenBySources(reference, scaled, 0.01)), 0.02 * valid);
  }
}

TEST(TrainingData, GroundTruthSeenOnlyMasksWhatNoSourceSeesAndKeepsTheRange) {
  TrainingDataOptions options = SmallOptions();
  TrainingSampleGenerator all(options, DataSplit::kTrain, 3, Library());
  options.ground_truth_seen_only = true;
  TrainingSampleGenerator seen(options, DataSplit::kTrain, 3, Library());
  int masked_somewhere = 0, total_kept = 0, total_dropped = 0;
  for (int64_t index : {0, 1, 2, 3}) {
    const TrainingSample full = all.Sample(index);
    const TrainingSample s = seen.Sample(index);
    EXPECT_EQ(s.depth_min, full.depth_min);
    EXPECT_EQ(s.depth_max, full.depth_max);
    EXPECT_EQ(cv::norm(s.reference.image, full.reference.image, cv::NORM_INF), 0.0);
    int kept = 0, dropped = 0;
    for (int r = 0; r < s.depth.rows; ++r)
      for (int c = 0; c < s.depth.cols; ++c) {
        const float d = s.depth.at<float>(r, c), f = full.depth.at<float>(r, c);
        if (d > 0) {
          EXPECT_EQ(d, f);
          ++kept;
        } else if (f > 0) {
          ++dropped;
        }
      }
    EXPECT_GT(kept, 0);
    masked_somewhere += dropped > 0;
    total_kept += kept;
    total_dropped += dropped;
  }
  EXPECT_GT(total_kept, total_dropped);
  EXPECT_GT(masked_somewhere, 0);  // some reference surface is occluded in or outside every source
}

TEST(TrainingData, ViewCountVariesPerSampleWithinItsBoundsAndRepeats) {
  TrainingDataOptions options = SmallOptions();
  options.num_views = 4;
  options.min_num_views = 2;
  TrainingSampleGenerator a(options, DataSplit::kTrain, 5, Library());
  TrainingSampleGenerator b(options, DataSplit::kTrain, 5, Library());
  std::set<size_t> counts;
  for (int64_t index = 0; index < 8; ++index) {
    SampleInfo info;
    const TrainingSample s = a.Sample(index, &info);
    ASSERT_GE(s.sources.size(), 1u);
    ASSERT_LE(s.sources.size(), 3u);
    EXPECT_EQ(info.sources.size(), s.sources.size());
    EXPECT_EQ(b.Sample(index).sources.size(), s.sources.size());
    counts.insert(s.sources.size());
  }
  EXPECT_GE(counts.size(), 2u);  // it does vary
  options.min_num_views = 5;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

TEST(TrainingData, RingDensityVariesPerSceneWithinItsBounds) {
  TrainingDataOptions options = SmallOptions();
  options.kinds = {"object_ring"};
  options.samples_per_scene = 1;
  options.min_ring_views = 6;
  TrainingSampleGenerator generator(options, DataSplit::kTrain, 9, Library());
  std::set<int> counts;
  for (int64_t index = 0; index < 6; ++index) {
    SampleInfo info;
    generator.Sample(index, &info);
    EXPECT_GE(info.num_cameras, 6);
    EXPECT_LE(info.num_cameras, 12);
    EXPECT_LT(info.reference, info.num_cameras);
    counts.insert(info.num_cameras);
  }
  EXPECT_GE(counts.size(), 2u);
  options.min_ring_views = 2;  // fewer cameras than views per sample
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

TEST(TrainingData, DepthRangeStretchVariesPerSampleAndKeepsTheImages) {
  TrainingDataOptions options = SmallOptions();
  options.samples_per_scene = 3;
  TrainingSampleGenerator fixed(options, DataSplit::kTrain, 4, Library());
  options.max_far_stretch = 3.0;
  options.min_near_stretch = 0.5;
  TrainingSampleGenerator stretched(options, DataSplit::kTrain, 4, Library());
  std::set<double> far_ratios;
  for (int64_t index = 0; index < 4; ++index) {
    const TrainingSample a = fixed.Sample(index);
    const TrainingSample b = stretched.Sample(index);
    // Same scene, views and ground truth: only the bounds move, and only outwards.
    EXPECT_EQ(cv::norm(a.reference.image, b.reference.image, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
    const double near_ratio = b.depth_min / a.depth_min, far_ratio = b.depth_max / a.depth_max;
    EXPECT_GE(near_ratio, 0.5 / 0.75 - 1e-9);
    EXPECT_LE(near_ratio, 1.0 + 1e-9);
    EXPECT_GE(far_ratio, 1.0 - 1e-9);
    EXPECT_LE(far_ratio, 3.0 / 1.25 + 1e-9);
    far_ratios.insert(far_ratio);
  }
  EXPECT_GE(far_ratios.size(), 3u);  // drawn per sample, not per run
  options.max_far_stretch = 1.1;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options.max_far_stretch = 3.0;
  options.min_near_stretch = 0.9;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

TEST(TrainingData, TheSamplesOfASceneAreDistinctViewsInAnyAccessOrder) {
  // 6 draws from 12-16 cameras repeat a view more often than not (at 12 cameras with probability 0.78).
  TrainingDataOptions options = SmallOptions();
  options.samples_per_scene = 6;
  TrainingSampleGenerator sequential(options, DataSplit::kValidation, 2, Library());
  TrainingSampleGenerator backwards(options, DataSplit::kValidation, 2, Library());
  std::vector<SampleInfo> infos(18);
  for (int64_t index = 0; index < 18; ++index) sequential.Sample(index, &infos[index]);
  for (int64_t scene = 0; scene < 3; ++scene) {
    std::set<int> references;
    for (int64_t index = 6 * scene; index < 6 * scene + 6; ++index) {
      EXPECT_EQ(infos[index].scene_seed, infos[6 * scene].scene_seed);
      EXPECT_TRUE(references.insert(infos[index].reference).second)
          << "sample " << index << " repeats view " << infos[index].reference;
    }
  }
  // The earlier samples of a scene are replayed, so a sample does not depend on what was drawn before it.
  for (int64_t index = 17; index >= 0; index -= 4) {
    SampleInfo info;
    backwards.Sample(index, &info);
    EXPECT_EQ(info.reference, infos[index].reference) << "sample " << index;
    EXPECT_EQ(info.sources, infos[index].sources) << "sample " << index;
  }
}

TEST(TrainingData, HeldOutSplitsUseHeldOutPhotos) {
  TrainingSampleGenerator train(SmallOptions(), DataSplit::kTrain, 1, Library());
  TrainingSampleGenerator test(SmallOptions(), DataSplit::kTest, 1, Library());
  SampleInfo train_info, test_info;
  train.Sample(0, &train_info);
  test.Sample(0, &test_info);
  EXPECT_NE(train_info.scene_seed, test_info.scene_seed);
  for (const std::string& name : train_info.texture_names)
    EXPECT_EQ(SplitOfTexture(name), TextureSplit::kTrain) << name;
  for (const std::string& name : test_info.texture_names) EXPECT_EQ(SplitOfTexture(name), TextureSplit::kTest) << name;
}

TEST(TrainingData, GeometricScoreFavoursSmallBaselinesAndSeesOcclusion) {
  // A fronto-parallel wall at depth 4 filling the reference view.
  SceneCamera reference = SceneCamera::LookAt({0, -4, 1}, {0, 0, 1});
  reference.width = 64;
  reference.height = 48;
  reference.K(0, 0) = reference.K(1, 1) = 60;
  reference.K(0, 2) = 32;
  reference.K(1, 2) = 24;
  cv::Mat wall(48, 64, CV_32F, cv::Scalar(4.0f));
  auto camera_at = [&](double x) {
    SceneCamera camera = SceneCamera::LookAt({x, -4, 1}, {x, 0, 1});
    camera.width = 64, camera.height = 48, camera.K(0, 0) = camera.K(1, 1) = 60, camera.K(0, 2) = 32,
    camera.K(1, 2) = 24;
    return camera;
  };
  // theta0 = 5 deg at depth 4 is a baseline of about 0.35; 2.0 is far beyond it.
  const double good = GeometricViewScore(reference, wall, camera_at(0.35), wall, 2);
  const double wide = GeometricViewScore(reference, wall, camera_at(2.0), wall, 2);
  EXPECT_GT(good, 2 * wide);
  EXPECT_GT(wide, 0);
  // The candidate's depth says something nearer hides the wall: nothing is shared.
  cv::Mat occluder(48, 64, CV_32F, cv::Scalar(2.0f));
  EXPECT_EQ(GeometricViewScore(reference, wall, camera_at(0.35), occluder, 2), 0.0);
  EXPECT_DOUBLE_EQ(PixelCentreCamera(reference).K(0, 2), 31.5);
}

}  // namespace
}  // namespace mvs
