// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/research/stereo_benchmark.h"

#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/workspace.h"
#include "evaluation/statistics.h"
#include "fusion_bridge/subprocess.h"
#include "pointmvsnet/research/scratch_workspace.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace mvs {

namespace fs = std::filesystem;

void StereoBenchmarkOptions::Check() const {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("benchmark_stereo: " + what); };
  if (!fs::is_regular_file(fs::path(workspace_path) / "stereo" / "patch-match.cfg")) {
    fail("--workspace_path " + workspace_path + ": not a dense workspace (no stereo/patch-match.cfg)");
  }
  if (output_path.empty()) fail("--output_path is empty");
  if (fs::weakly_canonical(output_path) == fs::weakly_canonical(workspace_path)) {
    fail("--output_path must not be the workspace (it is replaced)");
  }
  if (!fs::is_regular_file(binary_path)) fail("--binary_path " + binary_path + ": no such file");
  for (const BenchmarkConfig& config : configs) {
    if (!config.binary_path.empty() && !fs::is_regular_file(config.binary_path)) {
      fail("configuration '" + config.name + "': " + config.binary_path + ": no such file");
    }
  }
  if (!fs::is_regular_file(time_path)) fail(time_path + ": not found (apt install time)");
  if (configs.empty()) fail("--Benchmark.configs is empty");
  for (size_t i = 0; i < configs.size(); ++i) {
    if (configs[i].name.empty()) fail("a configuration without a name");
    for (size_t j = i + 1; j < configs.size(); ++j) {
      if (configs[i].name == configs[j].name) fail("two configurations are named '" + configs[i].name + "'");
    }
  }
  if (repeats < 1) fail("--Benchmark.repeats must be >= 1");
  if (peer_seconds_per_view < 0 || peer_rss_mb < 0) fail("the peer's figures must be >= 0");
  if ((peer_seconds_per_view > 0) != (peer_rss_mb > 0)) fail("give the peer's seconds a view and its RSS together");
  if (scene_views < 0) fail("--Benchmark.scene_views must be >= 0");
}

namespace {

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

struct ConfigFigures {
  std::vector<double> seconds;
  double peak_mb = 0;
  double MedianSeconds() const { return Median(seconds); }
};

ConfigFigures FiguresOf(const std::vector<BenchmarkRun>& runs, const std::string& config) {
  ConfigFigures figures;
  for (const BenchmarkRun& run : runs) {
    if (run.config != config) continue;
    figures.seconds.push_back(run.seconds);
    figures.peak_mb = std::max(figures.peak_mb, run.peak_mb);
  }
  return figures;
}

}  // namespace

std::string StereoBenchmarkTable(const std::vector<BenchmarkRun>& runs, const StereoBenchmarkOptions& o, int views,
                                 const std::string& map_size) {
  std::ostringstream out;
  out << "Whole `patch_match_stereo`, " << views << " views" << (map_size.empty() ? "" : " (maps " + map_size + ")")
      << ", median of " << o.repeats << " interleaved runs:\n\n";
  const bool peer = o.peer_seconds_per_view > 0;
  out << "| configuration | wall times | median s / view | peak RSS (max) | time / " << o.configs.front().name
      << " | RSS / " << o.configs.front().name << " |";
  std::string rule = "|---|---|---:|---:|---:|---:|";
  if (peer) {
    out << " time / " << o.peer_name << " (" << Format("%g", o.peer_seconds_per_view) << " s) | RSS / " << o.peer_name
        << " (" << Format("%g", o.peer_rss_mb) << " MB) |";
    rule += "---:|---:|";
  }
  if (o.scene_views > 0) {
    out << " " << o.scene_views << " views |";
    rule += "---:|";
  }
  out << "\n" << rule << "\n";
  const ConfigFigures base = FiguresOf(runs, o.configs.front().name);
  for (const BenchmarkConfig& config : o.configs) {
    const ConfigFigures figures = FiguresOf(runs, config.name);
    if (figures.seconds.empty()) continue;
    std::string times;
    for (const double s : figures.seconds) times += (times.empty() ? "" : ", ") + Format("%.1f s", s);
    const double per_view = views > 0 ? figures.MedianSeconds() / views : 0;
    out << "| " << config.name << " | " << times << " | " << Format("%.2f", per_view) << " | "
        << Format("%.0f MB", figures.peak_mb) << " | "
        << Format("%.2f", base.MedianSeconds() > 0 ? figures.MedianSeconds() / base.MedianSeconds() : 0) << " | "
        << Format("%.2f", base.peak_mb > 0 ? figures.peak_mb / base.peak_mb : 0) << " |";
    if (peer) {
      out << " " << Format("%.2f", per_view / o.peer_seconds_per_view) << " | "
          << Format("%.2f", figures.peak_mb / o.peer_rss_mb) << " |";
    }
    if (o.scene_views > 0) out << " " << Format("%.1f min", per_view * o.scene_views / 60) << " |";
    out << "\n";
  }
  return out.str();
}

namespace {

// The size of the first photometric depth map the run wrote, "WxH".
std::string MapSize(const fs::path& workspace) {
  for (const auto& entry : fs::directory_iterator(workspace / "stereo" / "depth_maps")) {
    if (entry.path().string().find(".photometric.bin") == std::string::npos) continue;
    const MatFile map = ReadMatFile(entry.path().string());
    return std::to_string(map.width()) + "x" + std::to_string(map.height());
  }
  return "";
}

}  // namespace

std::string RunStereoBenchmark(const StereoBenchmarkOptions& o) {
  o.Check();
  const int views = static_cast<int>(
      ReadPatchMatchConfig((fs::path(o.workspace_path) / "stereo" / "patch-match.cfg").string()).size());
  fs::remove_all(o.output_path);
  fs::create_directories(o.output_path);
  std::vector<BenchmarkRun> runs;
  std::string map_size;
  for (int repeat = 1; repeat <= o.repeats; ++repeat) {
    for (size_t k = 0; k < o.configs.size(); ++k) {
      const BenchmarkConfig& config = o.configs[k];
      const fs::path workspace = fs::path(o.output_path) / ("run_" + std::to_string(k));
      MakeScratchWorkspace(o.workspace_path, workspace.string());
      const fs::path time_file = workspace / "time.txt";
      const std::string& binary = config.binary_path.empty() ? o.binary_path : config.binary_path;
      std::vector<std::string> argv = {
          o.time_path,       "-f", "%e %M", "-o", time_file.string(), binary, "patch_match_stereo", "--workspace_path",
          workspace.string()};
      argv.insert(argv.end(), config.options.begin(), config.options.end());
      argv.insert(argv.end(), o.options.begin(), o.options.end());
      const SubprocessResult result = RunSubprocess(argv);
      const fs::path log = fs::path(o.output_path) / (config.name + "_" + std::to_string(repeat) + ".log");
      std::ofstream(log) << result.output;
      if (!result.Succeeded()) {
        throw std::runtime_error("benchmark_stereo: '" + config.name + "' failed (exit " +
                                 std::to_string(result.exit_code) + "; log " + log.string() + "):\n" +
                                 result.OutputTail(5));
      }
      BenchmarkRun run{config.name, repeat};
      double kilobytes = 0;
      std::ifstream(time_file) >> run.seconds >> kilobytes;
      if (!(run.seconds > 0) || !(kilobytes > 0)) {
        throw std::runtime_error("benchmark_stereo: " + time_file.string() + ": no '%e %M' figures from " +
                                 o.time_path);
      }
      run.peak_mb = kilobytes / 1024;
      runs.push_back(run);
      if (map_size.empty()) map_size = MapSize(workspace);
      std::cout << config.name << ", run " << repeat << " / " << o.repeats << ": " << Format("%.1f", run.seconds)
                << " s, peak RSS " << Format("%.0f", run.peak_mb) << " MB" << std::endl;
      fs::remove_all(workspace);
    }
  }
  const std::string table = StereoBenchmarkTable(runs, o, views, map_size);
  std::ofstream(fs::path(o.output_path) / "stereo_benchmark.md") << table;
  return table;
}

}  // namespace mvs
