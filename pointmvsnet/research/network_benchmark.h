// SPDX-License-Identifier: BSD-3-Clause
// What `colmap_pointmvsnet_research benchmark_network` measures: time, peak memory, multiply-accumulates and achieved
// GFLOP/s of each stage of Point-MVSNet (features, cost volume, 3D CNN, each flow iteration) on a rendered plane
// scene (plane_scene.h), against this CPU's peak measured with a large matrix product in the same run, and the
// tensor path the CPU kernels replace as the baseline of every ratio. Sizes above the coarse stage's limit are run
// a second time with the coarse stage on the full image. The plane sweep and the photometric refinement are timed
// on the same scene, all threads against one. A research tool: the per-view pipeline does not include it.
#pragma once

#include "pointmvsnet/depth_estimator.h"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace mvs {

struct NetworkBenchmarkOptions {
  std::string sizes = "640x480,1280x960";
  int num_views = 5;
  int num_depth_planes = 96;
  int num_iterations = 3;
  // As patch_match_stereo; sizes it decimates are also run with the coarse stage on the full image.
  int coarse_max_image_size = kDefaultCoarseMaxImageSize;
  int64_t chunk_points = kDefaultFlowChunkPoints;
  int num_threads = 0;
  std::string weights_path;  // empty: random weights (the cost does not depend on the values)
  // Sources left out per sample (-1: as the weights file says; random weights: 0). When > 0, every size is also
  // run with the plain variance (0) in the same process, the baseline of the ratio printed.
  int drop_worst_sources = -1;
  std::string markdown_path;  // also write the tables here
  int bfloat16 = -1;          // DepthEstimatorOptions::bfloat16
  bool reference = true;      // also run the tensor path (DepthEstimatorOptions::fused_kernels = false)
  int repeats = 3;            // measured calls per estimator; the times are their medians
  bool warmup = true;         // run each size once before measuring (first touch of memory is slow on VMs)
  // Also time the plane sweep and the photometric refinement on the same scene (ClassicalStageTimes).
  bool classical_stages = true;

  // The sizes as (width, height); throws naming a bad item.
  std::vector<std::pair<int, int>> Sizes() const;
  void Check() const;  // throws std::invalid_argument "benchmark_network: ..."
};

// Runs the benchmark, printing each size's tables as they are measured, and returns the whole report (markdown);
// also writes it to options.markdown_path when given.
std::string RunNetworkBenchmark(const NetworkBenchmarkOptions& options);

}  // namespace mvs
