// SPDX-License-Identifier: BSD-3-Clause
// The train command: a run stopped part-way and resumed from its checkpoint ends exactly where an
// uninterrupted run ends (step count, optimiser state, data order), and log rows written after the last
// checkpoint (a kill between the two) are dropped on resume rather than duplicated.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/testing/run_command.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "pointmvsnet/training/testing/real_sample_folder.h"
#include "pointmvsnet/training/training_data.h"
#include "pointmvsnet/training/training_log.h"
#include "pointmvsnet/weights_file_format.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace mvs {
namespace {

int RunTrain(const std::string& output, int max_steps, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"train",
                                   "--output_path",
                                   output,
                                   "--Train.image_width",
                                   "128",
                                   "--Train.image_height",
                                   "64",
                                   "--Train.num_depth_planes",
                                   "16",
                                   "--Train.steps_per_epoch",
                                   "2",
                                   "--Train.epochs",
                                   "3",
                                   "--Train.coarse_only_epochs",
                                   "1",
                                   "--Train.progress_every",
                                   "1",
                                   "--Train.checkpoint_every_steps",
                                   "1",
                                   "--Train.validation_samples",
                                   "1",
                                   "--Train.samples_per_scene",
                                   "8",
                                   "--Train.num_threads",
                                   "1",
                                   "--Train.max_steps",
                                   std::to_string(max_steps)};
  args.insert(args.end(), extra.begin(), extra.end());
  return RunCommand(std::move(args));
}

const TrainingLogRow* TrainRowAt(const std::vector<TrainingLogRow>& rows, int64_t step) {
  const TrainingLogRow* found = nullptr;
  for (const TrainingLogRow& row : rows)
    if (row.phase == "train" && row.step == step) {
      EXPECT_EQ(found, nullptr) << "step " << step << " logged twice";
      found = &row;
    }
  return found;
}

TEST(TrainCommand, ResumedRunMatchesAnUninterruptedOne) {
  TempDir dir;
  const std::string resumed = dir / "resumed", straight = dir / "straight";
  ASSERT_EQ(RunTrain(resumed, 3), 0);  // epoch 0 coarse only, then one end-to-end step
  {
    TrainingLogRow stale;  // as if the run was killed after logging step 99 but before its checkpoint
    stale.phase = "train";
    stale.step = 99;
    AppendTrainingLog(resumed + "/training_log.csv", stale);
  }
  ASSERT_EQ(RunTrain(resumed, 2), 0);
  ASSERT_EQ(RunTrain(straight, 5), 0);

  const std::vector<TrainingLogRow> a = ReadTrainingLog(resumed + "/training_log.csv");
  const std::vector<TrainingLogRow> b = ReadTrainingLog(straight + "/training_log.csv");
  for (const TrainingLogRow& row : a) EXPECT_NE(row.step, 99);
  for (int64_t step = 1; step <= 5; ++step) {
    const TrainingLogRow* x = TrainRowAt(a, step);
    const TrainingLogRow* y = TrainRowAt(b, step);
    ASSERT_NE(x, nullptr) << step;
    ASSERT_NE(y, nullptr) << step;
    EXPECT_NEAR(x->loss, y->loss, 1e-4 * std::abs(y->loss)) << "step " << step;
    EXPECT_EQ(std::isnan(x->loss_flow1), step <= 2) << "coarse-only epoch, then end to end";
  }
  int validations = 0;
  for (const TrainingLogRow& row : a) validations += row.phase == "validation";
  EXPECT_EQ(validations, 2);  // after steps 2 and 4
  std::ifstream info(resumed + "/point_mvsnet.weights.txt");
  const std::string text((std::istreambuf_iterator<char>(info)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("step=5\n"), std::string::npos) << text;
  EXPECT_TRUE(std::filesystem::exists(resumed + "/checkpoint.pmvs"));
  EXPECT_TRUE(std::filesystem::exists(resumed + "/training_curve.png"));
}

TEST(TrainCommand, TrainsAThirdFlowIterationWithAVaryingViewCount) {
  TempDir dir;
  const std::string output = dir / "three_flows";
  ASSERT_EQ(RunTrain(output, 4,
                     {"--Train.flow_scales", "0.125,0.25,0.5", "--Train.flow_step_fractions", "1,0.75,0.15",
                      "--Train.num_views", "4", "--Train.min_num_views", "2"}),
            0);
  const std::vector<TrainingLogRow> rows = ReadTrainingLog(output + "/training_log.csv");
  const TrainingLogRow* coarse_only = TrainRowAt(rows, 2);
  const TrainingLogRow* end_to_end = TrainRowAt(rows, 4);
  ASSERT_NE(coarse_only, nullptr);
  ASSERT_NE(end_to_end, nullptr);
  EXPECT_TRUE(std::isnan(coarse_only->loss_flow3));
  EXPECT_TRUE(std::isfinite(end_to_end->loss_flow3));
  EXPECT_GT(end_to_end->loss_flow3, 0.0);
  std::ifstream info(output + "/point_mvsnet.weights.txt");
  const std::string text((std::istreambuf_iterator<char>(info)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("trained_flow_scales=0.125,0.25,0.5\n"), std::string::npos) << text;
  EXPECT_NE(text.find("2-4 views"), std::string::npos) << text;

  // A schedule whose lists do not pair up, or that is not numbers, is an option error.
  EXPECT_THROW(RunTrain(dir / "bad", 1, {"--Train.flow_scales", "0.125,0.25", "--Train.flow_step_fractions", "1"}),
               std::invalid_argument);
  try {
    RunTrain(dir / "bad", 1, {"--Train.flow_scales", "0.125,quarter", "--Train.flow_step_fractions", "1,0.5"});
    ADD_FAILURE() << "no error for a non-number";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'quarter' in --Train.flow_scales"), std::string::npos) << error.what();
  }
}

// Two rendered pairs that share a frame, as a real set: one scene of three frames.
void WriteRealSet(const std::string& root) {
  const TrainingSample sample = RenderedFacadeSample(128, 64, 3, 3, /*supersampling=*/1);
  WriteRealSampleFolder(root + "/pair_000", sample, 0, 1);
  WriteRealSampleFolder(root + "/pair_001", sample, 1, 2);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(TrainCommand, TrainsOnRealScenesResumesThemAndValidatesOnRealViews) {
  TempDir dir;
  const std::string real = dir / "real";
  WriteRealSet(real);
  const std::vector<std::string> with_real = {"--Train.real_data_path",
                                              real,
                                              "--Train.real_fraction",
                                              "1",
                                              "--Train.real_max_image_size",
                                              "128",
                                              "--Train.real_validation_path",
                                              real,
                                              "--Train.real_validation_views",
                                              "2",
                                              "--Train.real_validation_max_image_size",
                                              "128"};
  const std::string resumed = dir / "resumed", straight = dir / "straight";
  ASSERT_EQ(RunTrain(resumed, 3, with_real), 0);
  ASSERT_EQ(RunTrain(resumed, 1, with_real), 0);
  ASSERT_EQ(RunTrain(straight, 4, with_real), 0);
  const std::vector<TrainingLogRow> a = ReadTrainingLog(resumed + "/training_log.csv");
  const std::vector<TrainingLogRow> b = ReadTrainingLog(straight + "/training_log.csv");
  for (int64_t step = 1; step <= 4; ++step) {
    const TrainingLogRow* x = TrainRowAt(a, step);
    const TrainingLogRow* y = TrainRowAt(b, step);
    ASSERT_NE(x, nullptr) << step;
    ASSERT_NE(y, nullptr) << step;
    EXPECT_NEAR(x->loss, y->loss, 1e-4 * std::abs(y->loss)) << "step " << step;  // the same real draws
  }
  // The real validation: the starting weights, then after each epoch (steps 2 and 4), two views each.
  const std::string csv = ReadText(straight + "/real_validation.csv");
  EXPECT_EQ(csv.rfind("step,epoch,hours,views,abs_rel,within_1pct", 0), 0u) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4) << csv;
  EXPECT_NE(csv.find("\n0,0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n4,"), std::string::npos) << csv;
  const std::string info = ReadText(straight + "/point_mvsnet.weights.txt");
  EXPECT_NE(info.find("real_data=" + real), std::string::npos) << info;
  EXPECT_NE(info.find("augment=per-view"), std::string::npos) << info;

  // Real samples have their own view counts: a batch of several is an option error; so is a real set without
  // a multi-view scene for validation.
  EXPECT_THROW(RunTrain(dir / "bad", 1, {"--Train.real_data_path", real, "--Train.batch_size", "2"}),
               std::invalid_argument);
  std::filesystem::remove_all(real + "/pair_001");
  EXPECT_THROW(RunTrain(dir / "bad2", 1, {"--Train.real_validation_path", real}), std::runtime_error);
}

// A statistics-only run from a weights file writes weights whose parameters are those of the file, byte for byte,
// with every batch-norm running mean moved, and says so in its description.
TEST(TrainCommand, StatisticsOnlyRunChangesNoParameter) {
  TempDir dir;
  const std::string start = dir / "start", adapted = dir / "adapted";
  ASSERT_EQ(RunTrain(start, 3), 0);
  ASSERT_EQ(
      RunTrain(adapted, 2, {"--Train.statistics_only", "1", "--Train.init_weights", start + "/point_mvsnet.weights"}),
      0);
  const std::string a = ReadText(start + "/point_mvsnet.weights"), b = ReadText(adapted + "/point_mvsnet.weights");
  const WeightsFileRecords ra = ParseWeightsFile(a, "start"), rb = ParseWeightsFile(b, "adapted");
  ASSERT_EQ(ra.tensors.size(), rb.tensors.size());
  int parameters = 0, means = 0, moved = 0;
  for (size_t i = 0; i < ra.tensors.size(); ++i) {
    const WeightsTensorRecord &x = ra.tensors[i], &y = rb.tensors[i];
    ASSERT_EQ(x.name, y.name);
    ASSERT_EQ(x.data_bytes, y.data_bytes);
    const bool same = a.compare(x.data_offset, x.data_bytes, b, y.data_offset, y.data_bytes) == 0;
    if (x.name.find("running_") == std::string::npos && x.name.find("num_batches") == std::string::npos) {
      ++parameters;
      EXPECT_TRUE(same) << x.name << " changed";
    } else if (x.name.find("running_mean") != std::string::npos) {
      ++means;
      moved += !same;
    }
  }
  EXPECT_GT(parameters, 50);
  EXPECT_GT(means, 5);
  EXPECT_EQ(moved, means);
  EXPECT_NE(ReadText(adapted + "/point_mvsnet.weights.txt").find("statistics_only=1"), std::string::npos);
}

}  // namespace
}  // namespace mvs
