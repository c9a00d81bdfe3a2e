// SPDX-License-Identifier: BSD-3-Clause
// Smoke test of the training path: the loss falls on one rendered sample; checkpoints resume exactly.
#include "pointmvsnet/training/trainer.h"
#include "pointmvsnet/research/plane_scene.h"
#include "pointmvsnet/weights_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <unistd.h>

namespace mvs {
namespace {

TrainingSample PlaneSample(double depth = 4.0) {
  const research::PlaneScene scene = research::RenderPlaneScene(128, 64, depth, {{0.1, 0.0}, {-0.1, 0.02}});
  TrainingSample sample;
  sample.reference = scene.reference;
  sample.sources = scene.sources;
  sample.depth_min = 2.5;
  sample.depth_max = 6.0;
  sample.depth = cv::Mat(64, 128, CV_32F, cv::Scalar(static_cast<float>(depth)));
  sample.depth(cv::Rect(0, 0, 8, 64)).setTo(0.0f);  // a strip without ground truth
  return sample;
}

TrainerOptions SmallTrainer() {
  TrainerOptions options;
  options.network.num_depth_planes = 16;
  options.coarse_only_epochs = 0;
  options.seed = 11;
  return options;
}

TEST(Trainer, LossDecreasesOnOneSample) {
  Trainer trainer(SmallTrainer());
  const std::vector<TrainingSample> batch{PlaneSample()};
  const TrainingLosses before = trainer.Step(batch);
  ASSERT_EQ(before.stages.size(), 3u);  // coarse + two flow iterations (training schedule)
  TrainingLosses last = before;
  for (int i = 0; i < 7; ++i) last = trainer.Step(batch);
  EXPECT_LT(last.total, 0.8 * before.total) << "before " << before.total << " after " << last.total;
  EXPECT_EQ(trainer.step(), 8);
}

// The running statistics inference uses follow the batch-norm momentum: at 1 they are the last step's own, so the
// evaluation of that sample repeats its training loss; at 1e-4 they stay near their start, and it does not. (Train mode
// normalises with the biased variance, running statistics keep the unbiased one: a few per cent apart.)
TEST(Trainer, BatchNormMomentumSetsWhatTheRunningStatisticsKeep) {
  const std::vector<TrainingSample> batch{PlaneSample()};
  auto gap = [&](double momentum) {
    TrainerOptions options = SmallTrainer();
    options.learning_rate = 1e-12;  // the weights stay as they are: only the statistics move
    options.batch_norm_momentum = momentum;
    Trainer trainer(options);
    const double trained = trainer.Step(batch).total;
    return std::abs(trainer.Evaluate(batch).total - trained) / trained;
  };
  const double follows = gap(1.0), stays = gap(1e-4);
  EXPECT_LT(follows, 0.15) << "momentum 1: " << follows;
  EXPECT_GT(stays, 3 * follows) << "momentum 1: " << follows << ", 1e-4: " << stays;
  TrainerOptions bad = SmallTrainer();
  bad.batch_norm_momentum = 0;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
}

// Statistics steps change the running statistics and nothing else: every parameter is bit for bit the same, and
// every PointFlow iteration runs although the coarse-only phase is on. The statistics become the mean of the steps'
// own, whatever the momentum option: after one step inference repeats that step's loss, after two the running
// means are the average of each step's alone.
TEST(Trainer, StatisticsStepsMoveOnlyTheRunningStatisticsToTheirMean) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("pointmvsnet_stats_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  TrainingSample darker = PlaneSample(5.0);  // other images and depth: other statistics
  for (InputView* view : {&darker.reference, &darker.sources[0], &darker.sources[1]})
    view->image.convertTo(view->image, -1, 0.5, 10.0);
  const std::vector<TrainingSample> first{PlaneSample()}, second{darker};
  TrainerOptions options = SmallTrainer();
  options.coarse_only_epochs = 2;
  auto tensors = [&](const Trainer& trainer) {
    trainer.SaveWeights(dir + "/w.weights");
    return ReadWeightsFile(dir + "/w.weights").tensors;
  };
  Trainer trainer(options);
  const auto initial = tensors(trainer);
  const double before = trainer.Evaluate(first).total;
  const TrainingLosses step = trainer.UpdateStatistics(first);
  EXPECT_EQ(step.stages.size(), 3u);  // coarse + both flow iterations, not the coarse-only phase's one stage
  EXPECT_EQ(trainer.step(), 1);
  const auto after_first = tensors(trainer);
  const double after = trainer.Evaluate(first).total;
  EXPECT_GT(std::abs(after - before), 0.02 * before) << "before " << before << " after " << after;
  EXPECT_LT(std::abs(after - step.total), 0.15 * step.total);  // the statistics are the step's own

  trainer.UpdateStatistics(second);
  const auto after_both = tensors(trainer);
  Trainer second_alone(options);
  second_alone.UpdateStatistics(second);
  const auto only_second = tensors(second_alone);
  ASSERT_EQ(initial.size(), after_both.size());
  int means = 0,
      differing = 0;  // the two steps' own statistics differ (not in the first layers: images are normalised)
  for (size_t i = 0; i < initial.size(); ++i) {
    const std::string& name = initial[i].first;
    ASSERT_EQ(name, after_both[i].first);
    if (name.find("running_") == std::string::npos && name.find("num_batches") == std::string::npos) {
      EXPECT_TRUE(torch::equal(initial[i].second, after_both[i].second)) << name << " changed";
      continue;
    }
    if (name.find("running_mean") == std::string::npos) continue;
    ++means;
    EXPECT_FALSE(torch::equal(initial[i].second, after_first[i].second)) << name << " did not move";
    const torch::Tensor mean = 0.5 * (after_first[i].second + only_second[i].second);
    EXPECT_TRUE(torch::allclose(after_both[i].second, mean, 1e-4, 1e-6))
        << name << " is not the mean of the two steps'";
    differing += !torch::allclose(after_first[i].second, only_second[i].second, 1e-3, 1e-5);
  }
  EXPECT_GT(means, 5);
  EXPECT_GT(differing, means / 2);
  std::filesystem::remove_all(dir);
}

// A statistics pass needs no label: an unlabelled sample moves every running statistic exactly as the same images with
// ground truth do, and returns no losses. A batch that mixes both is refused, and gradient steps refuse unlabelled
// ones.
TEST(Trainer, UnlabelledStatisticsPassMovesTheStatisticsAsALabelledOne) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("pointmvsnet_unlabelled_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  TrainingSample unlabelled = PlaneSample();
  unlabelled.depth = cv::Mat();
  auto statistics_after = [&](const TrainingSample& sample, TrainingLosses* losses) {
    Trainer trainer(SmallTrainer());
    *losses = trainer.UpdateStatistics({sample});
    trainer.SaveWeights(dir + "/w.weights");
    return ReadWeightsFile(dir + "/w.weights").tensors;
  };
  TrainingLosses labelled_losses, unlabelled_losses;
  const auto labelled = statistics_after(PlaneSample(), &labelled_losses);
  const auto without = statistics_after(unlabelled, &unlabelled_losses);
  EXPECT_EQ(labelled_losses.stages.size(), 3u);
  EXPECT_TRUE(unlabelled_losses.stages.empty());
  ASSERT_EQ(labelled.size(), without.size());
  for (size_t i = 0; i < labelled.size(); ++i)
    EXPECT_TRUE(torch::equal(labelled[i].second, without[i].second)) << labelled[i].first;

  Trainer trainer(SmallTrainer());
  EXPECT_THROW(trainer.UpdateStatistics({PlaneSample(), unlabelled}), std::invalid_argument);
  EXPECT_THROW(trainer.Step({unlabelled}), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

// A pass limited to some modules moves their statistics only; every other buffer stays bit for bit.
TEST(Trainer, StatisticsPassOfSomeModulesLeavesTheOthers) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("pointmvsnet_modules_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  TrainerOptions options = SmallTrainer();
  options.statistics_modules = {"coarse_feature", "flow_feature"};
  Trainer trainer(options);
  trainer.SaveWeights(dir + "/before.weights");
  trainer.UpdateStatistics({PlaneSample()});
  trainer.SaveWeights(dir + "/after.weights");
  const auto before = ReadWeightsFile(dir + "/before.weights").tensors,
             after = ReadWeightsFile(dir + "/after.weights").tensors;
  int features_moved = 0, others = 0;
  for (size_t i = 0; i < before.size(); ++i) {
    const std::string& name = before[i].first;
    if (name.find("running_mean") == std::string::npos) continue;
    const bool feature = name.find("model/coarse_feature") == 0 || name.find("model/flow_feature") == 0;
    if (feature) {
      features_moved += !torch::equal(before[i].second, after[i].second);
    } else {
      ++others;
      EXPECT_TRUE(torch::equal(before[i].second, after[i].second)) << name << " moved";
    }
  }
  EXPECT_GT(features_moved, 5);
  EXPECT_GT(others, 5);
  std::filesystem::remove_all(dir);
}

// With inference's tiles the statistics pass updates each layer once per tile: the running means stay close to the
// one-tile pass's (the same pixels, in parts; halos counted twice), but are not the same numbers.
TEST(Trainer, StatisticsPassInTilesStaysCloseToTheWholeMap) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("pointmvsnet_tiles_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  auto statistics_after = [&](int64_t chunk_points) {
    TrainerOptions options = SmallTrainer();
    options.statistics_chunk_points = chunk_points;
    Trainer trainer(options);
    trainer.UpdateStatistics({PlaneSample()});
    trainer.SaveWeights(dir + "/w.weights");
    return ReadWeightsFile(dir + "/w.weights").tensors;
  };
  const auto whole = statistics_after(0), tiled = statistics_after(4000);
  int flow_means = 0, differing = 0;
  for (size_t i = 0; i < whole.size(); ++i) {
    const std::string& name = whole[i].first;
    if (name.find("point_flow") == std::string::npos || name.find("running_mean") == std::string::npos) continue;
    ++flow_means;
    differing += !torch::equal(whole[i].second, tiled[i].second);
    const double scale = whole[i].second.abs().mean().item<double>() + 1e-3;
    EXPECT_LT((whole[i].second - tiled[i].second).abs().mean().item<double>(), 0.5 * scale) << name;
  }
  EXPECT_GT(flow_means, 3);
  EXPECT_GT(differing, 0);  // the tiles did run
  TrainerOptions bad = SmallTrainer();
  bad.statistics_chunk_points = 10;
  EXPECT_THROW(Trainer{bad}, std::invalid_argument);
  std::filesystem::remove_all(dir);
}

// With batch norm frozen a gradient step learns (parameters move, the loss falls) but leaves every running
// statistic bit for bit as it was.
TEST(Trainer, FrozenBatchNormStepsKeepTheRunningStatistics) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("pointmvsnet_frozen_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  TrainerOptions options = SmallTrainer();
  options.freeze_batch_norm = true;
  Trainer trainer(options);
  auto tensors = [&] {
    trainer.SaveWeights(dir + "/w.weights");
    return ReadWeightsFile(dir + "/w.weights").tensors;
  };
  const auto before = tensors();
  const std::vector<TrainingSample> batch{PlaneSample()};
  const double first = trainer.Step(batch).total;
  double last = first;
  for (int i = 0; i < 5; ++i) last = trainer.Step(batch).total;
  EXPECT_LT(last, first);
  const auto after = tensors();
  int statistics = 0, parameters_moved = 0;
  for (size_t i = 0; i < before.size(); ++i) {
    const std::string& name = before[i].first;
    const bool statistic = name.find("running_") != std::string::npos || name.find("num_batches") != std::string::npos;
    if (statistic) {
      ++statistics;
      EXPECT_TRUE(torch::equal(before[i].second, after[i].second)) << name << " moved";
    } else {
      parameters_moved += !torch::equal(before[i].second, after[i].second);
    }
  }
  EXPECT_GT(statistics, 10);
  EXPECT_GT(parameters_moved, 10);
  std::filesystem::remove_all(dir);
}

TEST(Trainer, LossDecreasesWithTheWorstSourceLeftOut) {
  // Four sources, so that the worst one is left out of the variance where three are visible.
  const research::PlaneScene scene =
      research::RenderPlaneScene(128, 64, 4.0, {{0.1, 0.0}, {-0.1, 0.02}, {0.0, 0.1}, {0.02, -0.1}});
  TrainingSample sample = PlaneSample();
  sample.sources = scene.sources;
  TrainerOptions options = SmallTrainer();
  options.network.drop_worst_sources = 1;
  Trainer trainer(options);
  const std::vector<TrainingSample> batch{sample};
  const TrainingLosses before = trainer.Step(batch);
  TrainingLosses last = before;
  for (int i = 0; i < 7; ++i) last = trainer.Step(batch);
  EXPECT_TRUE(std::isfinite(last.total));
  EXPECT_LT(last.total, 0.8 * before.total) << "before " << before.total << " after " << last.total;
}

TEST(Trainer, CheckpointResumesExactly) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("pointmvsnet_ckpt_" + std::to_string(::getpid()))).string();
  const std::vector<TrainingSample> batch{PlaneSample()};
  TrainerOptions options = SmallTrainer();
  Trainer a(options);
  a.SetEpoch(3);
  a.Step(batch);
  a.SaveCheckpoint(path);
  options.seed = 99;  // different initialisation: everything must come from the checkpoint
  Trainer b(options);
  b.LoadCheckpoint(path);
  EXPECT_EQ(b.epoch(), 3);
  EXPECT_EQ(b.step(), 1);
  EXPECT_DOUBLE_EQ(b.learning_rate(), a.learning_rate());
  EXPECT_NEAR(a.learning_rate(), 5e-4 * 0.9, 1e-12);
  const TrainingLosses la = a.Step(batch), lb = b.Step(batch);
  EXPECT_NEAR(la.total, lb.total, 1e-6 * std::abs(la.total));
  const TrainingLosses ea = a.Evaluate(batch), eb = b.Evaluate(batch);
  EXPECT_NEAR(ea.total, eb.total, 1e-5 * std::abs(ea.total));  // the optimiser state matched too
  std::filesystem::remove(path);
}

TEST(Trainer, RunsWhereTheDeviceOptionSaysAndItsCheckpointsMoveAcross) {
  TrainerOptions options = SmallTrainer();
  options.device = "gpu";
  EXPECT_THROW(Trainer{options}, std::invalid_argument);
  options.device = "cpu";
  Trainer cpu(options);
  EXPECT_EQ(cpu.device(), "cpu");
  // cuda: an error naming the reason where LibTorch has no device, else the model lives there; auto follows.
  options.device = "cuda";
  bool has_cuda = true;
  try {
    Trainer cuda(options);
    EXPECT_EQ(cuda.device(), "cuda");
  } catch (const std::runtime_error& error) {
    has_cuda = false;
    EXPECT_NE(std::string(error.what()).find("no CUDA device"), std::string::npos) << error.what();
  }
  options.device = "auto";
  Trainer automatic(options);
  EXPECT_EQ(automatic.device(), has_cuda ? "cuda" : "cpu");
  // A checkpoint written where `automatic` runs resumes on the CPU with the same losses.
  const std::string path =
      (std::filesystem::temp_directory_path() / ("pointmvsnet_device_" + std::to_string(::getpid()))).string();
  const std::vector<TrainingSample> batch{PlaneSample()};
  const TrainingLosses trained = automatic.Step(batch);
  EXPECT_TRUE(std::isfinite(trained.total));
  automatic.SaveCheckpoint(path);
  cpu.LoadCheckpoint(path);
  const TrainingLosses there = automatic.Evaluate(batch), here = cpu.Evaluate(batch);
  EXPECT_NEAR(there.total, here.total, 1e-4 * std::abs(there.total));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace mvs
