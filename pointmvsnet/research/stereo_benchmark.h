// SPDX-License-Identifier: BSD-3-Clause
// What `benchmark_stereo` measures: the whole `colmap_pointmvsnet patch_match_stereo` process per configuration
// (a preset, a method, any options) on one dense workspace, each run from empty maps, the configurations interleaved
// (A, B, C, A, B, C, ...) so that a neighbour's load falls on all alike. The wall time and the peak resident memory
// come from GNU time (`/usr/bin/time -f "%e %M"`): a small parent, so the child's own peak is what it reports. The
// table gives the median seconds a view, the peak RSS and the ratios against the first configuration of the same
// run, and against a peer's figures measured elsewhere when given.
#pragma once

#include <string>
#include <vector>

namespace mvs {

struct BenchmarkConfig {
  std::string name;
  std::vector<std::string> options;  // patch_match_stereo options, as typed
  std::string binary_path;           // empty: StereoBenchmarkOptions::binary_path (another build: a before / after)
};

struct BenchmarkRun {
  std::string config;
  int repeat = 0;
  double seconds = 0;  // wall time of the whole process
  double peak_mb = 0;  // peak resident memory, MiB
};

struct StereoBenchmarkOptions {
  std::string workspace_path;            // a dense workspace (its images, sparse model and patch-match.cfg are used)
  std::string output_path;               // scratch workspaces and the logs; the table as stereo_benchmark.md
  std::string binary_path;               // colmap_pointmvsnet
  std::vector<BenchmarkConfig> configs;  // the first is the baseline of the ratios
  std::vector<std::string> options;      // added to every run (e.g. --PatchMatchStereo.max_image_size 540)
  int repeats = 3;
  std::string peer_name = "peer";
  double peer_seconds_per_view = 0;  // > 0: the ratios against these figures too
  double peer_rss_mb = 0;
  int scene_views = 0;  // > 0: the whole-scene estimate for this many views at the median rate
  std::string time_path = "/usr/bin/time";

  void Check() const;  // throws std::invalid_argument naming the option
};

// The markdown table of `runs` (in `configs` order): wall times, median s / view, the largest peak RSS, the ratios.
// `views`: the workspace's view count; `map_size`: e.g. "544x408" (empty: not shown).
std::string StereoBenchmarkTable(const std::vector<BenchmarkRun>& runs, const StereoBenchmarkOptions& options,
                                 int views, const std::string& map_size);

// Runs every configuration `repeats` times, interleaved, printing each run as it ends; returns the table (also
// written to <output>/stereo_benchmark.md). Throws naming the configuration and its log when a run fails.
std::string RunStereoBenchmark(const StereoBenchmarkOptions& options);

}  // namespace mvs
