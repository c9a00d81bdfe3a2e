// SPDX-License-Identifier: BSD-3-Clause
// The training log: one CSV row per progress report and per validation pass, appended as training goes
// (so a killed run keeps its history), and the training curve drawn from it as a PNG.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mvs {

struct TrainingLogRow {
  std::string phase;  // "train" (running mean since the last row) or "validation"
  int64_t step = 0;
  int epoch = 0;
  double hours = 0;  // training wall-clock time so far, summed over sessions
  double learning_rate = 0;
  double seconds_per_step = 0;
  // L1 / step losses: total (mean over stages), coarse, flow_1..flow_3; NaN where a stage did not run.
  double loss = 0, loss_coarse = 0, loss_flow1 = 0, loss_flow2 = 0, loss_flow3 = 0;
  // Final stage's depth against ground truth: mean |d - d_gt| / depth range and the fractions of pixels within
  // 0.5 %, 1 % and 2 % of the true depth; NaN when not measured.
  double range_error = 0, within_0_5 = 0, within_1 = 0, within_2 = 0;
};

// Appends `row`, writing the header first when the file is new or empty. Throws naming the file, also when the
// file has an older header (rewrite it through ReadTrainingLog first).
void AppendTrainingLog(const std::string& path, const TrainingLogRow& row);
// Every row; throws naming the file and line on a malformed row or a header it does not know. Logs from before
// the loss_flow3 column read with loss_flow3 = NaN.
std::vector<TrainingLogRow> ReadTrainingLog(const std::string& path);

// Losses of training and validation (log scale) and validation accuracy against the step, written to `png_path`
// atomically. Needs at least one row.
void PlotTrainingCurve(const std::vector<TrainingLogRow>& rows, const std::string& png_path,
                       const std::string& title = "Point-MVSNet training");

}  // namespace mvs
