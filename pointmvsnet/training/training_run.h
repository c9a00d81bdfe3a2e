// SPDX-License-Identifier: BSD-3-Clause
// The run behind `colmap_pointmvsnet train`: Point-MVSNet trained on synthetic scenes rendered in memory and,
// optionally, real photographs with ground truth (spec section 4: L1 per stage divided by its depth step, RMSprop,
// step decay, coarse-only epochs first, then end to end; the Trainer, trainer.h), with progress lines, a CSV log,
// atomic checkpoints (weights + optimiser state) that a later run resumes, a synthetic and a real validation pass
// per epoch and the training curve as a PNG. No LibTorch types here.
#pragma once

#include "pointmvsnet/training/training_run_options.h"

#include <cstdint>
#include <string>
#include <vector>

namespace mvs {

// The files of a run under output_path.
struct TrainingRunPaths {
  std::string checkpoint;           // <output_path>/checkpoint.pmvs: weights, optimiser state, step and epoch
  std::string weights;              // <output_path>/point_mvsnet.weights, exported at every checkpoint and validation
  std::string info;                 // <output_path>/point_mvsnet.weights.txt: how the weights were trained
  std::string log;                  // <output_path>/training_log.csv (training_log.h)
  std::string real_validation_log;  // <output_path>/real_validation.csv
  std::string curve;                // curve_path, or <output_path>/training_curve.png
};
TrainingRunPaths RunPaths(const TrainingRunOptions& options);

// Keeps the rows of the training log at `path` up to `step` (those a checkpoint has seen, so that a resumed run
// does not log steps twice); removes the log when none is left. Returns the largest `hours` kept (0 without a log).
double TrimTrainingLog(const std::string& path, int64_t step);

struct TrainingRunResult {
  int64_t step = 0;  // the trainer's step at the end (the checkpoint's)
  int64_t steps_this_run = 0;
  bool resumed = false;  // from the checkpoint of an earlier run
  bool stopped = false;  // by SIGINT / SIGTERM (after a checkpoint)
  double hours = 0;      // training time in all, over every run of the folder
};

// Checks `options` and trains: creates output_path, resumes from its checkpoint (options.resume) or starts afresh
// (a fresh log; init_weights when given), then steps to epochs x steps_per_epoch or max_steps, with progress and
// log rows every progress_every steps, validation and a checkpoint at every epoch's end and checkpoints between.
// SIGINT and SIGTERM stop it after the current step with a checkpoint (their handlers are set for the run and
// restored after it). Progress goes to stdout.
TrainingRunResult RunTraining(const TrainingRunOptions& options);

}  // namespace mvs
