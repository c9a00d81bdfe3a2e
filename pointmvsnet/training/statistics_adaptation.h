// SPDX-License-Identifier: BSD-3-Clause
// Adapts the network's batch-norm statistics to the photographs of one COLMAP dense workspace, without labels: every
// layer's running mean and variance become the mean over forward passes of the workspace's own views in training
// mode (Trainer::UpdateStatistics; AdaBN, Li et al. 2016). The views, sources and depth ranges are those
// patch_match_stereo plans, and the passes run inference's schedule, tiles and coarse decimation, so each layer is
// normalised by statistics of the very images it will see. The parameters stay bit for bit those of the base
// weights. The result is <workspace>/stereo/point_mvsnet.adapted.weights, which records what made it; a later run
// (a resumed one, a shard, a Slurm task) reuses it when that record matches, else recomputes it. One process at a
// time computes it (a lock beside it), so every shard of a workspace gets the same file.
#pragma once

#include "pointmvsnet/network_config.h"
#include "pointmvsnet/training/workspace_samples.h"

#include <string>

namespace mvs {

struct StatisticsAdaptationOptions {
  std::string base_weights_path;  // required: the weights whose statistics are adapted
  int num_depth_planes = 96;      // inference's schedule (patch_match_stereo's --PointMVSNet.* values)
  int num_iterations = 3;
  std::vector<double> flow_step_fractions;  // empty: the test schedule's
  int max_image_size = -1;
  WorkingResolution working;  // inference's (DepthEstimatorOptions::working): the views scaled as it scales them
  int coarse_max_image_size = 640;
  int64_t chunk_points = kDefaultFlowChunkPoints;  // PointFlow tile of a pass (0: the whole map, one update)
  // Views passed: this many spread evenly over the workspace (all when it has no more). Each pass costs about one
  // network run of a view in training mode; the statistics settle after a few dozen views.
  int max_views = 40;
  // Each pass sees a crop of the reference of this share of its sides, at the scale inference sees it (the sources
  // whole), placed in turn at the centre and towards the four corners: the statistics of the image at a fraction of
  // the cost, which grows with the reference's pixels. 1: the whole image.
  double crop_share = 1.0;
  // Which layers adapt (TrainerOptions::statistics_modules): empty = all; {"coarse_feature", "flow_feature"} = the
  // 2-D feature networks only, which see the images (the cost volume and PointFlow keep their trained statistics).
  std::vector<std::string> modules;
  int num_threads = 0;             // 0: all cores
  std::string device = "auto";     // TrainerOptions::device
  WorkspaceSampleOptions samples;  // plan: as patch_match_stereo's; labels are not used

  void Check() const;  // throws std::invalid_argument naming the option
};

// <workspace>/stereo/point_mvsnet.adapted.weights.
std::string AdaptedWeightsPath(const std::string& workspace_path);

struct StatisticsAdaptationResult {
  std::string weights_path;
  bool reused = false;       // an earlier run's file matched the record
  std::string why_computed;  // when computed: "none yet", or what differs from the existing file's record
  size_t num_views = 0;      // views passed
  double seconds = 0;
};

// Computes (or reuses) the adapted weights of `workspace_path`; progress lines per view on stdout. Throws naming the
// file on unreadable base weights, an unwritable stereo folder, or a workspace without a computable view.
StatisticsAdaptationResult AdaptStatisticsToWorkspace(const std::string& workspace_path,
                                                      const StatisticsAdaptationOptions& options);

}  // namespace mvs
