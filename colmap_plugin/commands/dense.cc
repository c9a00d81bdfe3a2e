// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet dense: one shot from a dense workspace to fused.ply (our stereo, then COLMAP's fusion),
// and batch: the same over a folder of scene workspaces (Tanks and Temples layout), continuing past a
// failing scene and ending with a table of scenes, points and time.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/stereo_options.h"
#include "colmap_plugin/stereo/dense_scene.h"

#include <stdexcept>
#include <string>

namespace mvs {
namespace {

namespace po = boost::program_options;

constexpr const char* kDenseSummary = "patch_match_stereo, then `colmap stereo_fusion` into <workspace>/fused.ply";
constexpr const char* kBatchSummary =
    "dense over every scene workspace in a folder (<root>/<scene>/sparse ...), continuing past failures";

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
  return RunDenseBatch(stereo.stereo, fusion, root);
}

}  // namespace

MVS_REGISTER_COMMAND("dense", RunDense, kDenseSummary);
MVS_REGISTER_COMMAND("batch", RunBatch, kBatchSummary);

}  // namespace mvs
