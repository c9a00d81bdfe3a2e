// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet_research export_real_scene: its options, then RunRealSceneExport
// (pointmvsnet/research/real_scene_export.h).
#include "colmap_plugin/commands/command.h"
#include "pointmvsnet/research/real_scene_export.h"

#include <string>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "write one real multi-view scene (merged two-view samples with ground-truth depth) as a render_scene folder";

int RunExportRealScene(int argc, char** argv) {
  namespace po = boost::program_options;
  RealSceneExportOptions o;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("input_path", po::value<std::string>(&o.input_path)->required(),
       "folder of two-view samples (<name>/{images,gt_depth,sparse}, e.g. tum-rgbd-pairs)")
      ("output_path", po::value<std::string>(&o.output_path), "scene folder to write (created if needed)")
      ("RealScene.index", po::value<int>(&o.index)->default_value(o.index),
       "which scene to write: the N-th (from 0) with at least min_frames frames (-1: none)")
      ("RealScene.list", po::value<bool>(&o.list)->default_value(o.list),
       "print one line per scene with at least min_frames frames: index, name, frames")
      ("RealScene.min_frames", po::value<int>(&o.min_frames)->default_value(o.min_frames),
       "frames a merged scene needs to count (3: multi-view)")
      ("RealScene.register_poses", po::value<bool>(&o.register_poses)->default_value(o.register_poses),
       "register the frames' poses to each other through their ground-truth depth first (Ceres; frame 0 keeps its "
       "pose): sensor poses are off by a few pixels, which a fused comparison would otherwise measure");
  // clang-format on
  if (!ParseCommandOptions("export_real_scene", kSummary, options, argc, argv)) return 0;
  RunRealSceneExport(o);
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("export_real_scene", RunExportRealScene, kSummary);

}  // namespace mvs
