// SPDX-License-Identifier: BSD-3-Clause
// What `compare_fused` runs: the real validation. Each real multi-view scene of the TUM RGB-D pairs (two-view pairs
// that share a frame, merged; RunRealSceneExport) goes through COLMAP SfM with its known poses
// (TriangulateKnownPoses, known_pose_sfm.h), then through each method, which is patch_match_stereo with its own options
// run in this process, and the unchanged `colmap stereo_fusion --input_type geometric`. Every fused cloud is scored
// against the surface the cameras see (the Kinect depth maps imported and fused by COLMAP) at metric thresholds, and
// every method's maps per pixel against the Kinect depth; the tables are fused_comparison_table.h's.
#pragma once

#include <string>
#include <vector>

namespace mvs {

// One row set of the comparison: patch_match_stereo with these options (as typed, e.g. {"--PatchMatchStereo.method",
// "plane_sweep"}), added to the defaults.
struct ComparisonMethod {
  std::string name;
  std::vector<std::string> options;

  bool IsPlaneSweep() const;  // --PatchMatchStereo.method plane_sweep: scored as one map, no candidates
};

struct FusedComparisonOptions {
  std::string data_path;    // the two-view samples (tum-rgbd-pairs)
  std::string output_path;  // created; one folder per scene, the tables at the top
  std::string weights_path;
  std::vector<int> scenes;                              // export indices; empty: every scene of 3+ frames
  std::vector<double> thresholds = {0.02, 0.05, 0.10};  // metres
  std::vector<ComparisonMethod> methods;                // in table order
  // A row set of the first method's maps with the network's map removed (the first sweep's in its place, the other
  // sweeps as candidates), re-filtered: what the sweeps and the per-pixel choice reach without the network.
  bool without_network = false;
  std::vector<std::string> stereo_options;  // added to every method's (e.g. filter settings)
  bool register_poses = true;               // export_real_scene --RealScene.register_poses
  std::string colmap_path = "colmap";

  void Check() const;  // throws std::invalid_argument naming the option
};

// The name of the without-network row set.
extern const char* const kWithoutNetworkMethod;

// Runs the comparison; writes <output>/fused_real_table.md, pixel_real_table.md and summary_table.md, and returns
// the three tables (summary first) as printed.
std::string RunFusedComparison(const FusedComparisonOptions& options);

}  // namespace mvs
