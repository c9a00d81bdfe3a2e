// SPDX-License-Identifier: BSD-3-Clause
// Options of the Point-MVSNet network (architecture and schedule), free of LibTorch so that the rest of
// the project can set them. The architecture fields are stored in the weights file; the schedule fields
// (planes, iterations, steps, m, k) may change between training and inference.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace mvs {

// Points (hypotheses x pixels, halo included) per PointFlow tile. The tile's tensors take about 3 KB a point
// at inference; 2^17 keeps them near 400 MB, and the halo of 6 rows adds ~14 % at 540 px wide
// (docs/benchmark.md).
constexpr int64_t kDefaultFlowChunkPoints = int64_t{1} << 17;

// How activations are normalised. Batch norm is used with running (eval-mode) statistics at inference,
// which makes a pixel's result independent of the batch and of how the image is tiled; group norm needs
// no statistics but its result depends on the whole tile it sees, so tiled inference would differ.
enum class Normalization { kBatchNorm, kGroupNorm };
// How the coarse depth planes are spaced between depth_min and depth_max.
enum class DepthSpacing { kLinear, kInverse };
// What the coarse cost volume holds per plane: the variance of the raw features over the views (the paper's),
// or the mean over the sources of each channel group's correlation with the reference, features L2-normalised
// per group (as group-wise correlation MVS networks do): bounded, and blind to the features' scale.
enum class CoarseCost { kVariance, kGroupCorrelation };
std::string CoarseCostName(CoarseCost cost);                 // "variance" | "group_correlation"
CoarseCost CoarseCostFromName(const std::string& name);      // throws std::invalid_argument naming the value
std::string DepthSpacingName(DepthSpacing spacing);          // "linear" | "inverse"
DepthSpacing DepthSpacingFromName(const std::string& name);  // throws std::invalid_argument naming the value

struct NetworkConfig {
  // Architecture (must match the weights).
  Normalization normalization = Normalization::kBatchNorm;
  int coordinate_tiling = 8;  // the normalised xyz is repeated this often in the point features (24 ch)
  CoarseCost coarse_cost = CoarseCost::kVariance;
  int correlation_groups = 8;  // kGroupCorrelation: groups of the 64 coarse feature channels (divides 64)

  // Coarse stage.
  int num_depth_planes = 96;  // D, a multiple of 8
  DepthSpacing depth_spacing = DepthSpacing::kLinear;
  bool visibility_aware_variance = true;  // samples outside a view / behind it do not count as zeros
  // Per sample, this many worst-matching visible sources are left out of the variance (coarse volume and
  // PointFlow features) so that a source occluded at the true depth does not spoil it (VarianceAccumulator).
  int drop_worst_sources = 0;

  // PointFlow: one entry per iteration. Scales are powers of two in [1/8, 1], non-decreasing; steps are
  // fractions of the coarse depth interval of the view.
  std::vector<double> flow_scales = {0.125, 0.25, 0.5};
  std::vector<double> flow_step_fractions = {1.0, 0.75, 0.15};
  int hypotheses_half = 2;  // m: 2m+1 hypotheses along each reference ray
  int num_neighbors = 16;   // k of the kNN graph
  int knn_window = 5;       // the kNN searches a window of knn_window^3 (hypothesis, row, column)

  int num_flow_iterations() const { return static_cast<int>(flow_scales.size()); }
  // The paper's test schedule cut to the first `num_iterations` (0..4) iterations: scales 1/8, 1/4, 1/2 with
  // steps 1.0, 0.75, 0.15 of the coarse interval, and a fourth at full resolution with step 0.1.
  void UseTestSchedule(int num_iterations);
  // Throws std::invalid_argument naming the bad field.
  void Check() const;

  // key=value lines; FromText accepts what ToText writes (unknown keys are errors).
  std::string ToText() const;
  static NetworkConfig FromText(const std::string& text, const std::string& source_name);
  // True when the architecture fields (those that change weight names or shapes) agree.
  bool SameArchitecture(const NetworkConfig& other) const;
  // Takes the architecture fields of `other` (the weights'), keeping this schedule.
  void UseArchitectureOf(const NetworkConfig& other);
  // Channels of the coarse cost volume: 64 for the variance, correlation_groups for the correlation.
  int CoarseCostChannels() const;
};

// The training configuration of the authors (D = 48, two iterations at 1/8 and 1/4).
NetworkConfig TrainingNetworkConfig();

}  // namespace mvs
