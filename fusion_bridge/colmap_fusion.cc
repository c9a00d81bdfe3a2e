// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/colmap_fusion.h"

#include "colmap_plugin/formats/ply.h"
#include "fusion_bridge/subprocess.h"

#include <cctype>
#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

namespace mvs {

namespace fs = std::filesystem;

void StereoFusionOptions::Check() const {
  const auto fail = [](const std::string& what) { throw std::runtime_error("stereo fusion: " + what); };
  if (colmap_path.empty()) fail("colmap_path is empty");
  if (workspace_path.empty()) fail("workspace_path is empty");
  if (output_path.empty()) fail("output_path is empty");
  if (input_type != "photometric" && input_type != "geometric") {
    fail("input_type must be photometric or geometric, got '" + input_type + "'");
  }
  if (min_num_pixels < 1) fail("min_num_pixels must be >= 1");
  if (max_num_pixels < min_num_pixels) fail("max_num_pixels must be >= min_num_pixels");
  if (max_traversal_depth < 1) fail("max_traversal_depth must be >= 1");
  if (!(max_reproj_error > 0)) fail("max_reproj_error must be > 0");
  if (!(max_depth_error > 0)) fail("max_depth_error must be > 0");
  if (!(max_normal_error > 0 && max_normal_error <= 180)) fail("max_normal_error must lie in (0, 180]");
  if (check_num_images < 1) fail("check_num_images must be >= 1");
  if (max_image_size == 0 || max_image_size < -1) fail("max_image_size must be -1 or > 0");
}

namespace {

std::string Number(double value) {
  std::ostringstream text;
  text.precision(10);
  text << value;
  return text.str();
}

std::string JoinCommand(const std::vector<std::string>& argv) {
  std::string joined;
  for (const std::string& arg : argv) joined += (joined.empty() ? "" : " ") + arg;
  return joined;
}

// Lines of COLMAP's output worth showing: glog errors / fatal checks ("E2026...", "F2026...") and "ERROR:".
std::vector<std::string> ErrorLines(const std::string& log) {
  std::vector<std::string> lines;
  std::istringstream stream(log);
  std::string line;
  while (std::getline(stream, line)) {
    const bool glog_error =
        line.size() > 5 && (line[0] == 'E' || line[0] == 'F') && std::isdigit(line[1]) && std::isdigit(line[4]);
    if (glog_error || line.find("ERROR") != std::string::npos) lines.push_back(line);
  }
  return lines;
}

// The last lines of the output without glog's stack trace (addresses say nothing to a user).
std::string TailWithoutStackTrace(const std::string& log, int max_lines) {
  std::istringstream stream(log);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(stream, line)) {
    if (line.rfind("    @ ", 0) == 0 || line.rfind("*** Check failure stack trace", 0) == 0) continue;
    lines.push_back(line);
  }
  std::string tail;
  for (size_t i = lines.size() > static_cast<size_t>(max_lines) ? lines.size() - max_lines : 0; i < lines.size(); ++i) {
    tail += "    " + lines[i] + "\n";
  }
  return tail;
}

}  // namespace

std::vector<std::string> StereoFusionCommand(const StereoFusionOptions& options) {
  std::vector<std::string> argv = {options.colmap_path,
                                   "stereo_fusion",
                                   "--log_to_stderr",
                                   "1",  // COLMAP's glog lines into our captured output
                                   "--workspace_path",
                                   options.workspace_path,
                                   "--workspace_format",
                                   "COLMAP",
                                   "--input_type",
                                   options.input_type,
                                   "--output_type",
                                   "PLY",
                                   "--output_path",
                                   options.output_path,
                                   "--StereoFusion.num_threads",
                                   std::to_string(options.num_threads),
                                   "--StereoFusion.max_image_size",
                                   std::to_string(options.max_image_size),
                                   "--StereoFusion.min_num_pixels",
                                   std::to_string(options.min_num_pixels),
                                   "--StereoFusion.max_num_pixels",
                                   std::to_string(options.max_num_pixels),
                                   "--StereoFusion.max_traversal_depth",
                                   std::to_string(options.max_traversal_depth),
                                   "--StereoFusion.max_reproj_error",
                                   Number(options.max_reproj_error),
                                   "--StereoFusion.max_depth_error",
                                   Number(options.max_depth_error),
                                   "--StereoFusion.max_normal_error",
                                   Number(options.max_normal_error),
                                   "--StereoFusion.check_num_images",
                                   std::to_string(options.check_num_images)};
  if (!options.mask_path.empty()) {
    argv.push_back("--StereoFusion.mask_path");
    argv.push_back(options.mask_path);
  }
  return argv;
}

StereoFusionResult RunColmapStereoFusion(const StereoFusionOptions& options) {
  options.Check();
  const fs::path workspace(options.workspace_path);
  if (!fs::is_directory(workspace)) {
    throw std::runtime_error(options.workspace_path + ": workspace folder does not exist");
  }
  const fs::path fusion_cfg = workspace / "stereo" / "fusion.cfg";
  if (!fs::exists(fusion_cfg)) {
    throw std::runtime_error(fusion_cfg.string() +
                             ": missing; COLMAP fuses only the images listed there "
                             "(write it with the geometric_filter or fusion command)");
  }
  CheckColmapRuns(options.colmap_path);
  const fs::path output(options.output_path);
  if (output.has_parent_path()) fs::create_directories(output.parent_path());
  // COLMAP writes <path> and <path>.vis: both go to temporary names and replace the previous cloud only when
  // the fusion succeeded, so a failed run leaves the last good cloud as it was.
  const fs::path partial = output.string() + ".partial-" + std::to_string(::getpid()) + ".ply";
  const auto remove_partial = [&] {
    std::error_code ignored;
    fs::remove(partial, ignored);
    fs::remove(partial.string() + ".vis", ignored);
  };
  remove_partial();
  StereoFusionOptions to_partial = options;
  to_partial.output_path = partial.string();

  StereoFusionResult result;
  result.command = StereoFusionCommand(to_partial);
  SubprocessOptions subprocess_options;
  if (options.echo_output) {
    subprocess_options.on_output = [](const std::string& chunk) { std::cout << chunk << std::flush; };
  }
  const auto start = std::chrono::steady_clock::now();
  const SubprocessResult run = RunSubprocess(result.command, subprocess_options);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.log = run.output;

  const auto failure = [&](const std::string& what, const std::string& hint) {
    std::ostringstream message;
    message << "colmap stereo_fusion failed: " << what;
    for (const std::string& line : ErrorLines(run.output)) message << "\n  COLMAP: " << line;
    message << "\n  command: " << JoinCommand(result.command) << "\n  COLMAP's output (last lines):\n"
            << TailWithoutStackTrace(run.output, 15);
    if (!hint.empty()) message << "\n  hint: " << hint;
    return std::runtime_error(message.str());
  };
  struct PartialCleanup {
    std::function<void()> run;
    ~PartialCleanup() { run(); }
  } cleanup{remove_partial};
  if (!run.Succeeded()) {
    std::string status = run.signal != 0 ? "killed by signal " + std::to_string(run.signal) + " (exit status " +
                                               std::to_string(run.exit_code) + ")"
                                         : "exit status " + std::to_string(run.exit_code);
    throw failure(status,
                  "COLMAP aborts on a missing or unreadable depth / normal map and on an image name in "
                  "fusion.cfg that the model lacks; the COLMAP lines above say which");
  }
  if (!fs::exists(partial)) throw failure("it exited with 0 but wrote no " + partial.string(), "");
  result.num_points = ReadPlyVertexCount(partial.string());
  if (result.num_points < options.min_num_points) {
    throw failure(
        "it fused " + std::to_string(result.num_points) + " points (" + options.output_path + " is left as it was)",
        "too few views agree: lower --StereoFusion.min_num_pixels (now " + std::to_string(options.min_num_pixels) +
            ") or raise max_depth_error / max_reproj_error; "
            "fusion also needs sparse points with tracks in sparse/ and the images in images/");
  }
  // The .vis first: a cloud beside a stale visibility file would mislead COLMAP's meshers.
  const fs::path vis = output.string() + ".vis";
  if (fs::exists(partial.string() + ".vis")) {
    fs::rename(partial.string() + ".vis", vis);
  } else {
    std::error_code ignored;
    fs::remove(vis, ignored);
  }
  fs::rename(partial, output);
  return result;
}

void CheckColmapRuns(const std::string& colmap_path) {
  SubprocessResult run;
  try {
    run = RunSubprocess({colmap_path, "help"});
  } catch (const std::runtime_error& error) {
    throw std::runtime_error("--colmap_path " + colmap_path + ": cannot run it (" + error.what() +
                             "); install COLMAP (apt install colmap) or name its executable");
  }
  if (!run.Succeeded() || run.output.find("COLMAP") == std::string::npos) {
    throw std::runtime_error("--colmap_path " + colmap_path + ": `" + colmap_path +
                             " help` did not answer as COLMAP does (exit status " + std::to_string(run.exit_code) +
                             "); name COLMAP's executable");
  }
}

std::vector<std::string> WriteWorkspaceFusionConfig(const Workspace& workspace, const std::string& input_type,
                                                    const std::vector<std::string>& names) {
  std::vector<std::string> listed;
  if (names.empty()) {
    for (const View& view : workspace.views()) {
      if (fs::exists(workspace.DepthMapPath(view.name, input_type)) &&
          fs::exists(workspace.NormalMapPath(view.name, input_type))) {
        listed.push_back(view.name);
      }
    }
  } else {
    for (const std::string& name : names) {
      workspace.ViewIndex(name);  // throws for names the model lacks (COLMAP would abort on them)
      listed.push_back(name);
    }
  }
  if (listed.empty()) {
    throw std::runtime_error(workspace.FusionConfigPath() + ": no view has both " + input_type +
                             " depth and normal maps to fuse");
  }
  WriteFusionConfig(workspace.FusionConfigPath(), listed);
  return listed;
}

}  // namespace mvs
