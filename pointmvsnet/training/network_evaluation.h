// SPDX-License-Identifier: BSD-3-Clause
// The run behind `colmap_pointmvsnet_research evaluate_network`: the paper's per-iteration table on held-out data. For
// every test view it runs the network up to each PointFlow iteration (coarse, flow_1, ...) and the classical
// baseline (plane-sweep NCC stereo over the same source views, depth range and number of planes,
// pointmvsnet/methods/plane_sweep_method.h), brings every map to the final iteration's resolution and scores it
// with the evaluation library's depth metrics: mean and median absolute error relative to the depth range, the
// fractions of pixels within a few per cent of the true depth, completeness and time per view. Both methods are
// scored again after the same photometric filter (fusion_bridge/photometric_filter.h).
// Data: synthetic test scenes (seeds and photos training never sees), the TUM RGB-D pairs and the real
// multi-view scenes merged from them (real_scenes.h). No LibTorch types here.
#pragma once

#include "evaluation/depth_metrics.h"
#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/methods/photometric_refinement.h"
#include "pointmvsnet/methods/plane_sweep_stereo.h"
#include "pointmvsnet/network_config.h"
#include "pointmvsnet/training/training_data.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace mvs {

// The options of evaluate_network, one field per --Evaluate.* option (same defaults); errors name the options
// as the command line spells them. The command resolves its run-time defaults (the shipped weights, the source
// tree's TUM pairs) before it fills weights_path and tum_path.
struct EvaluateNetworkOptions {
  std::string weights_path;  // the network's weights file (must exist)
  int num_samples = 16;      // synthetic views (0: none)
  uint64_t seed = 1;
  std::string split = "test";  // synthetic split: test, or validation (tune settings there, report on test)
  // The final resolution: maps of 384x256, coarse stage at 384x256 (docs/training.md, "Resolution").
  int image_width = 768;
  int image_height = 512;
  int num_views = 3;
  int num_depth_planes = 48;
  std::string depth_spacing = "linear";                    // of the network's planes and the sweep's: linear | inverse
  int drop_worst_sources = -1;                             // DepthEstimatorOptions::drop_worst_sources (-1: as trained)
  int coarse_max_image_size = kDefaultCoarseMaxImageSize;  // as patch_match_stereo
  // > 1.25 / < 0.75: loose depth ranges drawn per view, as sparse points give them (TrainingDataOptions).
  double max_far_stretch = TrainingDataOptions().max_far_stretch;  // COLMAP-like ranges unless stretched
  double min_near_stretch = TrainingDataOptions().min_near_stretch;
  std::string flow_scales = "0.125,0.25,0.5";  // PointFlow iterations, comma-separated
  std::string flow_step_fractions = "1,0.75,0.15";
  std::string tum_path;          // TUM RGB-D pairs (real_scenes.h layout); empty: no real tables
  int tum_pairs = 20;            // the first pairs, two-view (0: no pair table)
  int tum_max_image_size = 640;  // the pairs' own size
  // The real multi-view validation: TUM pairs that share a frame merged into scenes of 3+ views, every frame a
  // reference with the frames that see it as sources (real_scenes.h). -1: all views, 0: no table.
  int tum_multiview_views = -1;
  int tum_multiview_sources = 4;
  // The given poses register the images only to a few pixels (docs/training.md, "TUM ground truth").
  bool tum_register_poses = true;
  PlaneSweepOptions sweep;      // the plane sweep's window and planes; its number of planes is num_depth_planes
  double min_confidence = 0.2;  // the photometric filter of the fusion bridge, on both methods
  std::string dump_path;        // per-view PNGs (image, truth, network, sweep, errors) and the raw maps (.bin)
  int num_threads = 1;          // LibTorch threads
  bool fused_kernels = true;    // DepthEstimatorOptions::fused_kernels
  int bfloat16 = -1;            // DepthEstimatorOptions::bfloat16
  // The NCC search around the last iteration's depth (patch_match_stereo's --PhotometricRefinement.*); when
  // enabled, one more row scores the refined maps; each entry of refinement_variants ("name=value,...", fields of
  // PhotometricRefinementOptions overriding these) adds another row (one network run serves them all).
  PhotometricRefinementOptions refinement;
  std::vector<std::string> refinement_variants;

  // Throws std::invalid_argument naming the option (std::runtime_error for a missing weights file).
  void Check() const;
  // The network's schedule: num_depth_planes, depth_spacing, flow_scales and flow_step_fractions, checked.
  NetworkConfig Schedule() const;
};

// The pixels a table scores: every ground-truth pixel, those some source sees, those every source sees
// (evaluation/covisibility.h).
enum class EvaluatedPixels { kValid, kSeenBySome, kSeenByAll };
constexpr int kNumEvaluatedPixelSets = 3;

// One row of the tables: a network stage (coarse, flow_1, ...), the plane sweep, or either after the filter.
struct EvaluatedMethod {
  std::string name;
  int width = 0, height = 0;  // of its maps (the network's own grid; the sweep's at the final iteration's)
  int views = 0;
  double seconds = 0;                                        // over all views
  std::array<DepthMetrics, kNumEvaluatedPixelSets> metrics;  // indexed by EvaluatedPixels

  const DepthMetrics& Metrics(EvaluatedPixels pixels) const { return metrics[static_cast<size_t>(pixels)]; }
};

// One data set of the evaluation (synthetic views, TUM pairs or TUM multi-view scenes) and its tables.
struct EvaluatedSet {
  std::string title;  // of its first table: "Synthetic test scenes", "TUM RGB-D pairs (real images)", ...
  int num_views = 0;
  // Rows: coarse, flow_1..K, plane sweep NCC, flow_K filtered, plane sweep NCC filtered.
  std::vector<EvaluatedMethod> methods;
  int drop_worst_sources = 0;  // how the network's variance treated the sources (resolved from the weights)
  double seen_by_some_share = 0, seen_by_all_share = 0;  // of the ground-truth pixels
  std::string markdown;                                  // its tables, each "### title", a note and the rows
};

struct NetworkEvaluation {
  std::vector<EvaluatedSet> sets;  // in the order synthetic, TUM pairs, TUM multi-view; the empty ones left out
  std::string markdown;            // every set's tables, as evaluate_network prints and writes them
};

// Checks `options` and runs the evaluation; progress goes to stdout, a line per view. Throws naming the data
// that cannot be read (no multi-view scene in tum_path, a source pose that does not register).
NetworkEvaluation EvaluateNetwork(const EvaluateNetworkOptions& options);

// Nearest-neighbour resampling of a w x h map to width x height (colmap_plugin/formats/camera.h): how every map is
// brought to the final iteration's grid. At the integer factors between iterations it picks the pixel the network's
// own upsampling picks.
std::vector<float> ResampleNearest(const std::vector<float>& map, int w, int h, int width, int height);

}  // namespace mvs
