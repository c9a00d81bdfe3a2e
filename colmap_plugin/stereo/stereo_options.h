// SPDX-License-Identifier: BSD-3-Clause
// What a dense stereo run is told: the workspace and the views, the method, each stage's options (the network, the
// sweeps, the refinement, the filters), the working resolutions, shards, resume and memory checks. The commands
// fill it from the command line (colmap_plugin/commands/stereo_options.h); RunStereo (stereo_runner.h) runs it.
#pragma once

#include "fusion_bridge/geometric_filter.h"
#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/methods/depth_method.h"
#include "pointmvsnet/methods/photometric_refinement.h"
#include "pointmvsnet/methods/plane_sweep_method.h"
#include "pointmvsnet/methods/plane_sweep_stereo.h"
#include "view_selection/depth_range.h"
#include "view_selection/stereo_view_plan.h"

#include <string>
#include <vector>

namespace mvs {

struct StereoOptions {
  std::string workspace_path;
  std::string workspace_format = "COLMAP";
  std::string weights_path;  // empty: the shipped weights (weights/point_mvsnet.weights)
  // A registered stereo method (pointmvsnet/methods/depth_method.h): point_mvsnet (the network) | plane_sweep
  // (the classical NCC baseline over the same sources and num_depth_planes planes, at the full processing
  // size; no weights needed).
  std::string method = "point_mvsnet";
  // The options of the methods that declare their own (pointmvsnet/methods/method_options_section.h), parsed by the
  // commands: the plane sweep's (--PlaneSweep.*, PlaneSweep()) and a further method's; the network's group is filled
  // from the fields below.
  DepthMethodOptions method_options;
  // The plane sweep's options (its window, planes, further windows and working resolution), which the plane_sweep
  // method and the network's sweep candidates both start from; its number of planes is SweepNumPlanes().
  const PlaneSweepMethodOptions& PlaneSweep() const { return method_options.Get<PlaneSweepMethodOptions>(); }
  PlaneSweepMethodOptions& MutablePlaneSweep() { return method_options.Mutable<PlaneSweepMethodOptions>(); }
  int SweepNumPlanes() const { return PlaneSweep().num_planes > 0 ? PlaneSweep().num_planes : num_depth_planes; }
  // Planes of the network's sweep candidates (-1: SweepNumPlanes()). The per-pixel choice loses nothing with half
  // the network's 96 on the real validation, at less time (docs/quality.md, "Every stage").
  int sweep_candidate_num_planes = 48;
  int CandidateSweepNumPlanes() const {
    return sweep_candidate_num_planes > 0 ? sweep_candidate_num_planes : SweepNumPlanes();
  }

  // Network and inference (--PointMVSNet.*).
  int max_image_size = -1;  // longest side of the maps written, -1 = image size
  // The resolution the network works at, below the maps' (--PointMVSNet.working_*; the sweeps' is
  // PlaneSweep().working): its maps are upsampled to the maps' size (fusion_bridge/depth_sampling.h), where the
  // refinement and the geometric filter work. On the real validation half the maps' size loses nothing for the
  // network and the sweeps and saves most of their time (docs/quality.md, "Working resolution").
  WorkingResolution network_working = kDefaultWorkingResolution;
  // The max_image_size each stage passes to NetworkImageSize for a view of width x height.
  int NetworkMaxImageSize(int width, int height) const {
    return network_working.StageMaxImageSize(width, height, max_image_size);
  }
  int SweepMaxImageSize(int width, int height) const {
    return PlaneSweep().working.StageMaxImageSize(width, height, max_image_size);
  }
  // The coarse stage sees images decimated by powers of 2 to at most this side (-1: the full image); it was
  // trained at 320x256 and loses accuracy on much larger grids (docs/training.md, "Resolution").
  int coarse_max_image_size = kDefaultCoarseMaxImageSize;
  int num_source_views = 4;  // at most this many of the selected sources (5 views with the reference)
  int num_depth_planes = 96;
  int drop_worst_sources = -1;  // DepthEstimatorOptions::drop_worst_sources (-1: as the weights were trained)
  // PointFlow iterations (<= those of the schedule: maps at 1/8, 1/4, 1/2 of the working size). Two: the
  // refinement and the sweeps' candidates give the detail a third would, on the real validation, at less time
  // (docs/quality.md, "Every stage").
  int num_iterations = 2;
  // Comma-separated depth steps of the iterations as fractions of the coarse interval; empty = the paper's
  // test schedule (1, 0.75, 0.15, 0.1) cut to num_iterations.
  std::string flow_step_fractions;
  std::string device = "auto";   // auto | cpu | cuda
  std::string gpu_index = "-1";  // COLMAP's: the CUDA device (first of a comma list); -1 = the first device
  int num_threads = -1;          // -1 = all cores
  bool foveated = false;         // refine only where coarse confidence is low or depth changes sharply
  // The network's batch-norm statistics adapted to this workspace's images before the first view
  // (pointmvsnet/training/statistics_adaptation.h), over at most adapt_max_views views: by default those of the two
  // feature networks, which see the images (a pass of them alone costs a fraction of a view's network run).
  bool adapt_statistics = true;
  int adapt_max_views = 40;
  double adapt_crop_share = 0.5;                         // StatisticsAdaptationOptions::crop_share
  int64_t adapt_chunk_points = kDefaultFlowChunkPoints;  // StatisticsAdaptationOptions::chunk_points (0: one tile)
  std::vector<std::string> adapt_modules = {"coarse_feature", "flow_feature"};  // (empty: all)
  // Maps written at the size of the images fed to the network (the last iteration's maps upsampled without
  // mixing surfaces: fusion_bridge/depth_sampling.h), not at the last iteration's resolution (half of it): the
  // fused clouds of the real validation gain at every threshold (docs/quality.md gives the figures).
  bool upsample_maps = true;
  // The NCC search around the network's depth (pointmvsnet/methods/photometric_refinement.h), run on the maps
  // at the size they are written (after upsample_maps); the network's maps only, the plane sweep stays as it is.
  PhotometricRefinementOptions refinement;
  // With the refinement, the network's depth before it is written too (stereo/depth_maps/<name>.unrefined.bin),
  // a further candidate of the geometric filter. Off by default: beside the plane sweep's candidates it lowers
  // the fused F of the real validation; without them (sweep_candidate false) it raises it (docs/quality.md).
  bool keep_unrefined = false;
  // The network's views also get the plane sweep's depth (stereo/depth_maps/<name>.sweep.bin, the sweep's
  // planes and window), a further candidate of the geometric filter's per-pixel choice: where the network's
  // start is wrong the sweep is often right, and the sources' agreement tells which. (This candidate is not
  // refined photometrically: on the real validation that gained nothing for its time; docs/quality.md.)
  bool sweep_candidate = true;
  // With sweep_candidate, further sweeps of each network view with windows of these shares of the image's longest
  // side (PlaneSweepOptions::window_share; 9x9 and 31x31 at 640 px), written as <name>.sweep_1.bin, sweep_2, ...:
  // further candidates of the per-pixel choice. The fine window follows small shapes, the wide one matches weak
  // texture; the sources' agreement picks the one that fits. Two windows were chosen on the real validation: they
  // raise its fused F at every threshold, and a third extra window lowered it (docs/quality.md).
  std::vector<double> extra_sweep_window_shares = kDefaultExtraSweepWindowShares;
  bool fused_kernels = true;  // DepthEstimatorOptions::fused_kernels (false: the tensor path, for comparisons)
  int bfloat16 = -1;          // DepthEstimatorOptions::bfloat16 (-1: where the CPU has AVX512_BF16)

  DepthRangeOptions depth_range;  // depth_min / depth_max overrides

  // Filters: confidence thresholds applied to the photometric maps written (COLMAP's `filter`), and the
  // geometric consistency filter writing *.geometric.bin (COLMAP's `geom_consistency`).
  bool filter = false;  // off by default, as GeometricFilterOptions::use_photometric_filter (docs/quality.md)
  std::vector<double> min_confidence = {0.2, 0.1};  // coarse, flow (authors' code)
  bool geom_consistency = true;
  GeometricFilterOptions geometric;

  // Which views: all entries of patch-match.cfg, or those named, or an index range, then a shard of them.
  std::vector<std::string> image_names;
  int first_view = 0;   // index range [first_view, last_view) into the patch-match.cfg entries
  int last_view = -1;   // -1 = to the end
  int shard_index = 0;  // this machine takes entries with position % shard_count == shard_index
  int shard_count = 1;
  bool overwrite = false;  // recompute views whose maps exist
  // COLMAP's allow_missing_files: a view whose image is missing is skipped, a missing source is replaced by
  // the next best; otherwise a missing image a selected view needs stops the run before any work.
  bool allow_missing_files = false;
  // Before any work, the largest view's peak memory is estimated (stereo_memory.h) and the run refused when it
  // cannot fit in the machine's available memory.
  bool check_memory = true;

  void Check() const;  // throws std::invalid_argument naming the option
  // flow_step_fractions as numbers (empty: the schedule's); throws naming the option on a bad item.
  std::vector<double> FlowStepFractions() const;
  int CudaDeviceIndex() const;  // from gpu_index
  // How each view's sources and depth range are planned (num_source_views, depth_range, allow_missing_files).
  StereoViewPlanOptions ViewPlanOptions() const;
  // The sweep kinds the views' maps use, SweepMapKind(0 .. n-1) (with method plane_sweep the first is the view's own
  // map): with more than the default, the geometric filter reads the further ones too.
  size_t NumSweepMapKinds() const;
};

// "i/n" -> (i, n); throws on malformed text.
void ParseShard(const std::string& text, int* index, int* count);

}  // namespace mvs
