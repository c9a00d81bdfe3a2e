// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/dense_scene.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <vector>

namespace mvs {

namespace fs = std::filesystem;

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

int RunDenseBatch(const StereoOptions& stereo, const StereoFusionOptions& fusion, const std::string& root) {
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
    results.push_back(RunDenseScene(stereo, fusion, scenes[i]));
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

}  // namespace mvs
