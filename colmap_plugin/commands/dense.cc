// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet dense: one shot from a dense workspace to fused.ply (our stereo, then COLMAP's fusion),
// and batch: the same over a folder of scene workspaces (Tanks and Temples layout), continuing past a
// failing scene and ending with a table of scenes, points and time.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/stereo_options.h"
#include "fusion_bridge/colmap_fusion.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace mvs {
namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;

constexpr const char* kDenseSummary = "patch_match_stereo, then `colmap stereo_fusion` into <workspace>/fused.ply";
constexpr const char* kBatchSummary =
    "dense over every scene workspace in a folder (<root>/<scene>/sparse ...), continuing past failures";

struct SceneResult {
  std::string name;
  bool ok = false;
  size_t views_done = 0, views_skipped = 0, views_failed = 0;
  size_t num_points = 0;
  double seconds = 0;
  std::string error;
};

// Stereo then fusion of one workspace. Fusion runs only on the maps that exist (failed views are left out).
SceneResult RunDenseScene(StereoOptions stereo, StereoFusionOptions fusion, const std::string& workspace_path) {
  SceneResult result;
  result.name = fs::path(workspace_path).filename().string();
  const auto start = std::chrono::steady_clock::now();
  try {
    CheckColmapRuns(fusion.colmap_path);  // before the stereo's long work, not after it
    stereo.workspace_path = workspace_path;
    const StereoReport report = RunStereo(stereo);
    PrintStereoReport(report);
    result.views_done = report.Count(StereoViewReport::Status::kDone);
    result.views_skipped = report.Count(StereoViewReport::Status::kSkipped);
    result.views_failed = report.Count(StereoViewReport::Status::kFailed);
    fusion.workspace_path = workspace_path;
    if (fusion.output_path.empty()) fusion.output_path = (fs::path(workspace_path) / "fused.ply").string();
    const bool deferred = report.fusion_input_type.empty() && !report.geometric_filter_note.empty();
    if (deferred) {
      // Other shards still have views: the one that completes them fuses.
      std::cout << "Fusion deferred: " << report.geometric_filter_note << std::endl;
    } else {
      if (report.fusion_input_type.empty()) {
        throw std::runtime_error(report.geometric_filter_error.empty()
                                     ? workspace_path + ": no view has maps to fuse"
                                     : "geometric filter: " + report.geometric_filter_error);
      }
      fusion.input_type = report.fusion_input_type;  // fusion.cfg lists the views
      std::cout << "\nStereo fusion (colmap stereo_fusion, " << fusion.input_type << " maps)" << std::endl;
      const StereoFusionResult fused = RunColmapStereoFusion(fusion);
      result.num_points = fused.num_points;
      std::cout << "Fused " << fused.num_points << " points into " << fusion.output_path << std::endl;
    }
    result.ok = report.ExitCode() == 0;
    if (!result.ok) {
      result.error = result.views_failed > 0 ? std::to_string(result.views_failed) + " views failed"
                                             : std::to_string(report.views_without_maps.size()) + " views without maps";
    }
  } catch (const std::exception& error) {
    result.error = error.what();
    std::cout << "ERROR: " << error.what() << std::endl;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

int RunDense(int argc, char** argv) {
  po::options_description options("Options");
  StereoCommandOptions stereo;
  StereoFusionOptions fusion;
  stereo.Add(&options);
  // clang-format off
  options.add_options()("output_path", po::value<std::string>(&fusion.output_path)->default_value(""),
                        "fused point cloud (empty = <workspace>/fused.ply)");
  // clang-format on
  AddStereoFusionOptions(&options, &fusion);
  if (!ParseCommandOptions("dense", kDenseSummary, options, argc, argv, &StereoCommandOptions::Presets())) {
    return 0;
  }
  stereo.Finish("dense");
  const SceneResult result = RunDenseScene(stereo.stereo, fusion, stereo.stereo.workspace_path);
  if (!result.error.empty() && result.num_points == 0) throw std::runtime_error(result.error);
  return result.ok ? 0 : 2;
}

int RunBatch(int argc, char** argv) {
  po::options_description options("Options");
  std::string root;
  StereoCommandOptions stereo;
  StereoFusionOptions fusion;
  // clang-format off
  options.add_options()("root_path", po::value<std::string>(&root)->required(),
                        "folder of scene workspaces, each a COLMAP dense workspace; fused.ply goes into each");
  // clang-format on
  stereo.Add(&options, /*with_workspace=*/false);
  AddStereoFusionOptions(&options, &fusion);
  stereo.stereo.workspace_path = "(per scene)";
  if (!ParseCommandOptions("batch", kBatchSummary, options, argc, argv, &StereoCommandOptions::Presets())) {
    return 0;
  }
  stereo.Finish("dense");
  if (!fs::is_directory(root)) throw std::runtime_error(root + ": batch root folder does not exist");
  std::vector<std::string> scenes;
  for (const auto& entry : fs::directory_iterator(root)) {
    if (entry.is_directory() && fs::is_directory(entry.path() / "sparse")) scenes.push_back(entry.path().string());
  }
  std::sort(scenes.begin(), scenes.end());
  if (scenes.empty()) throw std::runtime_error(root + ": no scene workspaces (sub-folders with sparse/) found");
  std::vector<SceneResult> results;
  for (size_t i = 0; i < scenes.size(); ++i) {
    std::cout << "\n==============================================================================\n"
              << "Scene " << i + 1 << " / " << scenes.size() << ": " << scenes[i]
              << "\n==============================================================================" << std::endl;
    results.push_back(RunDenseScene(stereo.stereo, fusion, scenes[i]));
  }
  std::printf("\n%-28s %6s %6s %6s %10s %10s  %s\n", "scene", "done", "skip", "fail", "points", "time [s]", "status");
  int failed = 0;
  for (const auto& r : results) {
    std::printf("%-28s %6zu %6zu %6zu %10zu %10.1f  %s\n", r.name.c_str(), r.views_done, r.views_skipped,
                r.views_failed, r.num_points, r.seconds, r.ok ? "ok" : r.error.substr(0, 80).c_str());
    failed += !r.ok;
  }
  return failed > 0 ? 2 : 0;
}

}  // namespace

MVS_REGISTER_COMMAND("dense", RunDense, kDenseSummary);
MVS_REGISTER_COMMAND("batch", RunBatch, kBatchSummary);

}  // namespace mvs
