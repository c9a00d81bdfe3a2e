// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet_research benchmark_stereo: its options, then RunStereoBenchmark
// (pointmvsnet/research/stereo_benchmark.h).
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/stereo/shipped_files.h"
#include "pointmvsnet/research/scratch_workspace.h"
#include "pointmvsnet/research/stereo_benchmark.h"

#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "time and peak memory of whole patch_match_stereo runs per configuration (presets, methods, options) on one "
    "workspace, interleaved, with the ratios";

int RunBenchmarkStereo(int argc, char** argv) {
  namespace po = boost::program_options;
  StereoBenchmarkOptions o;
  o.binary_path = ProductBinaryPath();
  std::string configs =
      "default|;fast|--PatchMatchStereo.preset fast;one plane sweep|--PatchMatchStereo.method "
      "plane_sweep";
  std::string options_text;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("workspace_path", po::value<std::string>(&o.workspace_path)->required(),
       "a dense workspace (image_undistorter output); its maps are not touched")
      ("output_path", po::value<std::string>(&o.output_path)->required(),
       "folder to write (replaced): the runs' logs and stereo_benchmark.md")
      ("binary_path", po::value<std::string>(&o.binary_path)->default_value(o.binary_path),
       "the colmap_pointmvsnet to run")
      ("Benchmark.configs", po::value<std::string>(&configs)->default_value(configs),
       "';'-separated 'name|patch_match_stereo options[|binary]' (a binary of another build: before and after in one "
       "run); the first is the baseline of the ratios")
      ("Benchmark.options", po::value<std::string>(&options_text)->default_value(options_text),
       "patch_match_stereo options added to every run (space-separated)")
      ("Benchmark.repeats", po::value<int>(&o.repeats)->default_value(o.repeats), "runs of each configuration")
      ("Benchmark.peer_name", po::value<std::string>(&o.peer_name)->default_value(o.peer_name),
       "the name of the peer whose figures are given")
      ("Benchmark.peer_seconds_per_view", DoubleValue(&o.peer_seconds_per_view),
       "a peer's seconds a view on the same views, measured elsewhere (0: no peer columns)")
      ("Benchmark.peer_rss_mb", DoubleValue(&o.peer_rss_mb), "the peer's peak RSS in MB")
      ("Benchmark.scene_views", po::value<int>(&o.scene_views)->default_value(o.scene_views),
       "> 0: a column with the time a scene of this many views takes at the median rate")
      ("time_path", po::value<std::string>(&o.time_path)->default_value(o.time_path),
       "GNU time (apt install time), which measures each run's wall time and peak memory");
  // clang-format on
  if (!ParseCommandOptions("benchmark_stereo", kSummary, options, argc, argv)) return 0;
  std::istringstream list(configs);
  for (std::string item; std::getline(list, item, ';');) {
    const size_t bar = item.find('|');
    if (bar == std::string::npos || bar == 0) {
      throw std::invalid_argument("benchmark_stereo: --Benchmark.configs: '" + item + "' is not 'name|options'");
    }
    const std::string rest = item.substr(bar + 1);
    const size_t second_bar = rest.find('|');
    o.configs.push_back(BenchmarkConfig{item.substr(0, bar), OptionWords(rest.substr(0, second_bar)),
                                        second_bar == std::string::npos ? "" : rest.substr(second_bar + 1)});
  }
  o.options = OptionWords(options_text);
  std::cout << "\n" << RunStereoBenchmark(o);
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("benchmark_stereo", RunBenchmarkStereo, kSummary);

}  // namespace mvs
