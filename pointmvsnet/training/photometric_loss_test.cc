// SPDX-License-Identifier: BSD-3-Clause
// The photometric self-supervision: on a textured plane seen by two sources the loss is least at the true depth
// and its gradient points there; the trainer takes unlabelled samples with it and refuses them without it.
#include "pointmvsnet/training/photometric_loss.h"

#include "pointmvsnet/research/plane_scene.h"
#include "pointmvsnet/training/trainer.h"
#include "pointmvsnet/view_input.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mvs {
namespace {

constexpr double kPlaneDepth = 4.0;

ModelInput PlaneInput(const research::PlaneScene& scene) {
  std::vector<PreparedView> views{PrepareView(scene.reference, -1, torch::kCPU)};
  for (const InputView& source : scene.sources) views.push_back(PrepareView(source, -1, torch::kCPU));
  return BatchInput({views}, {2.5}, {6.0});
}

// The plane seen by two sources, without a label.
TrainingSample UnlabelledPlaneSample() {
  const research::PlaneScene scene = research::RenderPlaneScene(128, 64, kPlaneDepth, {{0.1, 0.0}, {-0.1, 0.02}});
  TrainingSample sample;
  sample.reference = scene.reference;
  sample.sources = scene.sources;
  sample.depth_min = 2.5;
  sample.depth_max = 6.0;
  return sample;
}

TEST(PhotometricLoss, LeastAtTheTrueDepthWithAGradientTowardsIt) {
  const research::PlaneScene scene = research::RenderPlaneScene(128, 64, kPlaneDepth, {{0.1, 0.0}, {-0.1, 0.02}});
  const ModelInput input = PlaneInput(scene);
  const PhotometricLossOptions options;
  for (const double scale : {0.125, 0.25, 0.5}) {
    const int64_t h = std::lround(64 * scale), w = std::lround(128 * scale);
    const auto loss_at = [&](double factor) {
      return PhotometricLoss(torch::full({1, 1, h, w}, kPlaneDepth * factor), scale, input, options)
          .photometric.item<double>();
    };
    const double at_truth = loss_at(1.0);
    for (const double factor : {0.9, 0.95, 1.05, 1.1}) EXPECT_LT(at_truth, loss_at(factor)) << scale << " x" << factor;
    const PhotometricLossTerms truth = PhotometricLoss(torch::full({1, 1, h, w}, kPlaneDepth), scale, input, options);
    EXPECT_GT(truth.seen_fraction, 0.5) << scale;
    // A little too far: the gradient of the loss over the map is positive (a step of descent brings it nearer).
    const torch::Tensor depth = torch::full({1, 1, h, w}, kPlaneDepth * 1.04).requires_grad_(true);
    PhotometricLoss(depth, scale, input, options).total.backward();
    EXPECT_GT(depth.grad().sum().item<double>(), 0.0) << scale;
  }
  // A flat map has no smoothness cost; a noisy one has.
  const PhotometricLossTerms flat = PhotometricLoss(torch::full({1, 1, 32, 64}, kPlaneDepth), 0.5, input, options);
  EXPECT_NEAR(flat.smoothness.item<double>(), 0.0, 1e-6);
  const PhotometricLossTerms noisy =
      PhotometricLoss(kPlaneDepth + 0.3 * torch::rand({1, 1, 32, 64}), 0.5, input, options);
  EXPECT_GT(noisy.smoothness.item<double>(), 1e-3);
}

TEST(PhotometricLoss, TheTrainerLearnsFromUnlabelledSamplesOnlyWhenAsked) {
  TrainingSample sample = UnlabelledPlaneSample();
  TrainerOptions options;
  options.network.num_depth_planes = 16;
  options.coarse_only_epochs = 0;
  options.seed = 11;
  EXPECT_THROW(Trainer(options).Step({sample}), std::invalid_argument);
  options.unlabelled_loss = "photometric";
  Trainer trainer(options);
  const TrainingLosses first = trainer.Step({sample});
  ASSERT_EQ(first.stages.size(), 3u);  // coarse + two flow iterations
  for (const double stage : first.stages) EXPECT_TRUE(std::isfinite(stage) && stage > 0) << stage;
  TrainingLosses last = first;
  for (int i = 0; i < 9; ++i) last = trainer.Step({sample});
  EXPECT_LT(last.total, first.total) << "first " << first.total << " last " << last.total;
  options.unlabelled_loss = "photometrc";
  EXPECT_THROW(Trainer{options}, std::invalid_argument);
}

TEST(PhotometricLoss, TheCheckScoresTheTruthLowerThanAnUntrainedNetwork) {
  TrainingSample sample = UnlabelledPlaneSample();
  TrainerOptions options;
  options.network.num_depth_planes = 16;
  options.seed = 11;
  const Trainer trainer(options);
  EXPECT_THROW(trainer.CheckPhotometricLoss(sample), std::invalid_argument) << "no ground truth";
  sample.depth = cv::Mat(64, 128, CV_32F, cv::Scalar(kPlaneDepth));
  const PhotometricCheck check = trainer.CheckPhotometricLoss(sample);
  EXPECT_NEAR(check.truth_fraction, 1.0, 1e-6);
  // Random weights put the plane anywhere in the range; the rendered plane matches its sources at its depth.
  EXPECT_LT(check.at_truth, 0.8 * check.at_prediction) << check.at_truth << " " << check.at_prediction;
  // Where the truth has no depth the network's stays: with none at all both are the same map.
  sample.depth.setTo(0.0f);
  const PhotometricCheck none = trainer.CheckPhotometricLoss(sample);
  EXPECT_EQ(none.truth_fraction, 0.0);
  EXPECT_DOUBLE_EQ(none.at_truth, none.at_prediction);
}

}  // namespace
}  // namespace mvs
