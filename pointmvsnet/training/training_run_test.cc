// SPDX-License-Identifier: BSD-3-Clause
// The training run behind the train command, called as a library: its options' checks and network, the files
// of a run, the log trimmed to a checkpoint, and a run that ends and one that resumes it, as its result tells.
// (Resumed runs against uninterrupted ones, real data: colmap_plugin/commands/train_test.cc.)
#include "pointmvsnet/training/training_run.h"

#include "colmap_plugin/formats/testing/temp_dir.h"
#include "fusion_bridge/testing/plane_scene.h"
#include "pointmvsnet/training/training_log.h"

#include <cmath>

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace mvs {
namespace {

// A run of two steps an epoch at 128x64, D = 16, without validation.
TrainingRunOptions SmallRun(const std::string& output) {
  TrainingRunOptions options;
  options.output_path = output;
  options.image_width = 128;
  options.image_height = 64;
  options.num_depth_planes = 16;
  options.steps_per_epoch = 2;
  options.epochs = 1;
  options.coarse_only_epochs = 1;
  options.progress_every = 1;
  options.validation_samples = 0;
  options.samples_per_scene = 8;
  return options;
}

std::string ErrorOfRun(const TrainingRunOptions& options) {
  try {
    RunTraining(options);
  } catch (const std::exception& error) {
    return error.what();
  }
  return "";
}

std::string ErrorOf(const TrainingRunOptions& options) {
  try {
    options.Check();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(TrainingRun, OptionsNameTheCommandLineOptionTheyReject) {
  TrainingRunOptions options = SmallRun("out");
  EXPECT_EQ(ErrorOf(options), "");
  EXPECT_EQ(ErrorOf(TrainingRunOptions()), "train: --output_path is empty");
  options.flow_step_fractions = "1";
  EXPECT_NE(ErrorOf(options).find("--Train.flow_step_fractions needs one step per entry"), std::string::npos);
  options.flow_scales = "0.125,quarter";
  EXPECT_NE(ErrorOf(options).find("'quarter' in --Train.flow_scales"), std::string::npos);
  options = SmallRun("out");
  options.device = "tpu";
  EXPECT_NE(ErrorOf(options).find("--Train.device"), std::string::npos);
  options = SmallRun("out");
  options.real_data_path = "real";
  options.batch_size = 2;
  EXPECT_NE(ErrorOf(options).find("--Train.real_data_path"), std::string::npos);
  options.real_fraction = 0;  // no real steps: batches are fine
  EXPECT_EQ(ErrorOf(options), "");
}

TEST(TrainingRun, NetworkIsTheTrainingScheduleWithTheOptions) {
  TrainingRunOptions options = SmallRun("out");
  options.flow_scales = "0.125,0.25,0.5";
  options.flow_step_fractions = "1,0.75,0.15";
  options.normalization = "group_norm";
  options.drop_worst_sources = 1;
  const NetworkConfig network = options.Network();
  EXPECT_EQ(network.num_depth_planes, 16);
  EXPECT_EQ(network.drop_worst_sources, 1);
  EXPECT_EQ(network.flow_scales, (std::vector<double>{0.125, 0.25, 0.5}));
  EXPECT_EQ(network.flow_step_fractions, (std::vector<double>{1, 0.75, 0.15}));
  EXPECT_EQ(network.normalization, Normalization::kGroupNorm);
  EXPECT_EQ(TrainingRunOptions().Network().flow_scales, TrainingNetworkConfig().flow_scales);
}

TEST(TrainingRun, FilesOfARunLieUnderItsFolder) {
  TrainingRunOptions options = SmallRun("/runs/a");
  TrainingRunPaths paths = RunPaths(options);
  EXPECT_EQ(paths.checkpoint, "/runs/a/checkpoint.pmvs");
  EXPECT_EQ(paths.weights, "/runs/a/point_mvsnet.weights");
  EXPECT_EQ(paths.info, "/runs/a/point_mvsnet.weights.txt");
  EXPECT_EQ(paths.log, "/runs/a/training_log.csv");
  EXPECT_EQ(paths.real_validation_log, "/runs/a/real_validation.csv");
  EXPECT_EQ(paths.curve, "/runs/a/training_curve.png");
  options.curve_path = "/pictures/curve.png";
  EXPECT_EQ(RunPaths(options).curve, "/pictures/curve.png");
}

TEST(TrainingRun, TrimsTheLogToTheCheckpointsStep) {
  TempDir dir;
  const std::string log = dir / "training_log.csv";
  EXPECT_EQ(TrimTrainingLog(log, 10), 0.0);  // no log yet
  for (int step = 1; step <= 5; ++step) {
    TrainingLogRow row;
    row.phase = step == 4 ? "validation" : "train";
    row.step = step;
    row.hours = 0.1 * step;
    AppendTrainingLog(log, row);
  }
  EXPECT_DOUBLE_EQ(TrimTrainingLog(log, 3), 0.3);
  const std::vector<TrainingLogRow> rows = ReadTrainingLog(log);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows.back().step, 3);
  EXPECT_DOUBLE_EQ(TrimTrainingLog(log, 0), 0.0);  // nothing a checkpoint has seen: no log
  EXPECT_FALSE(std::filesystem::exists(log));
}

TEST(TrainingRun, RunsToItsLastStepAndALaterRunResumes) {
  TempDir dir;
  const std::string output = dir / "run";
  const TrainingRunResult first = RunTraining(SmallRun(output));
  EXPECT_EQ(first.step, 2);
  EXPECT_EQ(first.steps_this_run, 2);
  EXPECT_FALSE(first.resumed);
  EXPECT_FALSE(first.stopped);
  EXPECT_GT(first.hours, 0.0);
  const TrainingRunPaths paths = RunPaths(SmallRun(output));
  for (const std::string& path : {paths.checkpoint, paths.weights, paths.info, paths.log, paths.curve})
    EXPECT_TRUE(std::filesystem::exists(path)) << path;
  EXPECT_FALSE(std::filesystem::exists(paths.real_validation_log));  // no real validation asked for
  EXPECT_EQ(ReadTrainingLog(paths.log).size(), 2u);                  // a row a step

  // One more epoch, one step of it in this run: resumed from the checkpoint, the log continued.
  TrainingRunOptions more = SmallRun(output);
  more.epochs = 2;
  more.max_steps = 1;
  const TrainingRunResult second = RunTraining(more);
  EXPECT_TRUE(second.resumed);
  EXPECT_EQ(second.step, 3);
  EXPECT_EQ(second.steps_this_run, 1);
  EXPECT_GE(second.hours, first.hours);
  EXPECT_EQ(ReadTrainingLog(paths.log).size(), 3u);

  // A run that does not resume starts afresh, with a fresh log.
  TrainingRunOptions fresh = SmallRun(output);
  fresh.resume = false;
  fresh.max_steps = 1;
  const TrainingRunResult third = RunTraining(fresh);
  EXPECT_FALSE(third.resumed);
  EXPECT_EQ(third.step, 1);
  EXPECT_EQ(ReadTrainingLog(paths.log).size(), 1u);
}

// Self-training: the views of a dense workspace with its geometric maps as labels train on every step (the plane's
// exact depths here), and the run's description says where its labels came from; a workspace without geometric maps
// is refused before any step, naming it.
// A small run in `dir` training on every step on a 3-view plane workspace at `workspace`.
TrainingRunOptions WorkspaceRun(const TempDir& dir, const std::string& workspace) {
  testing::PlaneSceneOptions scene;
  scene.num_views = 3;
  testing::WritePlaneWorkspace(workspace, scene);
  TrainingRunOptions options = SmallRun(dir / "run");
  options.workspace_data_path = workspace;
  options.workspace_fraction = 1.0;
  options.workspace_max_image_size = 128;
  return options;
}

// Runs `options` (two steps) and returns its log rows, each with a finite, positive loss.
std::vector<TrainingLogRow> RunTwoSteps(const TrainingRunOptions& options) {
  EXPECT_EQ(RunTraining(options).step, 2);
  const std::vector<TrainingLogRow> rows = ReadTrainingLog(RunPaths(options).log);
  EXPECT_EQ(rows.size(), 2u);
  for (const TrainingLogRow& row : rows) {
    EXPECT_TRUE(std::isfinite(row.loss));
    EXPECT_GT(row.loss, 0.0);
  }
  return rows;
}

TEST(TrainingRun, SelfTrainsOnAWorkspacesGeometricMaps) {
  TempDir dir;
  const std::string workspace = dir / "dense";
  TrainingRunOptions options = WorkspaceRun(dir, workspace);
  options.augment = false;
  const std::string refused = ErrorOfRun(options);
  EXPECT_NE(refused.find(workspace), std::string::npos) << refused;
  EXPECT_NE(refused.find("geometric depth maps"), std::string::npos) << refused;

  for (const auto& entry : std::filesystem::directory_iterator(workspace + "/stereo/depth_maps")) {
    const std::string path = entry.path().string();
    const std::string suffix = ".photometric.bin";
    if (path.size() > suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0)
      std::filesystem::copy_file(path, path.substr(0, path.size() - suffix.size()) + ".geometric.bin");
  }
  for (const TrainingLogRow& row : RunTwoSteps(options)) {
    EXPECT_GT(row.within_2, 0.0);  // scored against the workspace's labels, not an empty map
  }
  const std::string info = ReadFileBytes(RunPaths(options).info);
  EXPECT_NE(info.find("workspace_data=" + workspace), std::string::npos) << info;
}

// Photometric self-supervision: a workspace without any depth map trains on every step with
// --Train.workspace_labels none (the loss of the sources warped through the predicted depth), its rows carry no
// accuracy (no label to score), and the description says so; a wrong label kind is refused.
TEST(TrainingRun, TrainsPhotometricallyOnAWorkspaceWithoutLabels) {
  TempDir dir;
  const std::string workspace = dir / "dense";
  TrainingRunOptions options = WorkspaceRun(dir, workspace);
  std::filesystem::remove_all(workspace + "/stereo/depth_maps");  // nothing a label could come from
  options.workspace_labels = "photometric";
  EXPECT_NE(ErrorOfRun(options).find("--Train.workspace_labels must be geometric or none"), std::string::npos);
  options.workspace_labels = "none";
  for (const TrainingLogRow& row : RunTwoSteps(options)) EXPECT_TRUE(std::isnan(row.within_2));
  const std::string info = ReadFileBytes(RunPaths(options).info);
  EXPECT_NE(info.find("photometric self-supervision: no labels"), std::string::npos) << info;
}

}  // namespace
}  // namespace mvs
