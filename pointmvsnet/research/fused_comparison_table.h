// SPDX-License-Identifier: BSD-3-Clause
// The figures of the fused comparison (compare_fused): one row per method and scene, the pooled and mean rows of
// each method, the per-pixel figures pooled over the scenes, and the summary that docs and the README show, as
// markdown tables.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mvs {

// Tanks-and-Temples scores of one fused cloud at one threshold, in percent. A cloud with no points has no precision.
struct FusedScore {
  bool has_precision = true;
  double precision = 0;
  double recall = 0;
  double f = 0;
};

// One method on one scene. `status` is "ok", or "failed: <step>" (SfM, stereo, fusion, ...), which leaves the row
// out of the pooled and mean rows.
struct FusedRow {
  std::string method;
  int scene_index = 0;
  std::string scene_name;
  int views = 0;
  std::string status = "ok";
  int64_t points = 0;              // of the fused cloud
  int64_t gt_points = 0;           // of the ground-truth cloud
  double seconds = 0;              // of the stereo, all views
  std::vector<FusedScore> scores;  // one per threshold

  bool Ok() const { return status == "ok"; }
};

// One map type of one method on one scene against the ground-truth depth: pixel counts (evaluate_depth's).
struct PixelRow {
  std::string method;
  std::string map;  // e.g. "geometric (fused)"
  int scene_index = 0;
  int64_t gt_pixels = 0;
  int64_t predicted_pixels = 0;
  int64_t within[3] = {0, 0, 0};  // predicted pixels within 1, 2 and 5 % of the ground truth
};

// The F-score of a precision and a recall (0 when both are 0).
double FScore(double precision, double recall);

// Per method (in `methods` order): one row per scene, then "pooled" (precision weighted by fused points, recall by
// ground-truth points, F of the two) and "mean" (per-scene figures averaged) over the scenes that succeeded.
// `thresholds` in metres, one per FusedScore.
std::string FusedTable(const std::vector<FusedRow>& rows, const std::vector<std::string>& methods,
                       const std::vector<double>& thresholds);

// Per method and map (in order of first appearance): the pixel counts pooled over the scenes. Completeness: predicted
// of ground-truth pixels; within: of the predicted pixels; the last column: ground-truth pixels within 2 %.
std::string PixelTable(const std::vector<PixelRow>& rows);

// One line per method: pooled F at each threshold; the share of the ground-truth pixels within 2 % of its own map
// (the first of `own_maps` it has: what the method wrote before the geometric filter) and of its filtered map (the
// one fused, `fused_map`); the stereo's seconds a view. What the README's real-validation table shows.
std::string SummaryTable(const std::vector<FusedRow>& rows, const std::vector<PixelRow>& pixels,
                         const std::vector<std::string>& methods, const std::vector<double>& thresholds,
                         const std::vector<std::string>& own_maps = {"refined (photometric)", "photometric"},
                         const std::string& fused_map = "geometric (fused)");

}  // namespace mvs
