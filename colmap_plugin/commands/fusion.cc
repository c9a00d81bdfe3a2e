// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet fusion: its options (defaults for few-view learned depth), then FuseWorkspace
// (colmap_plugin/stereo/workspace_fusion.h).
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/fusion_options.h"

#include <string>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "fuse the depth maps into a point cloud: normals, photometric + geometric filter, colmap stereo_fusion";

int RunFusion(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string workspace_path;
  bool geometric = true;
  FilterCommandOptions filter;
  StereoFusionOptions fusion;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("workspace_path", po::value<std::string>(&workspace_path)->required(),
       "COLMAP dense workspace with stereo/depth_maps/<name>.photometric.bin")
      ("output_path", po::value<std::string>(&fusion.output_path), "fused point cloud (default <workspace>/fused.ply)")
      ("GeometricFilter.enable", po::value<bool>(&geometric)->default_value(geometric),
       "1: filter into *.geometric.bin and fuse those; 0: fuse the photometric maps as they are")
      ("allow_partial", po::value<bool>(&filter.allow_partial)->default_value(filter.allow_partial),
       "fuse even when some views of patch-match.cfg have no depth maps (else exit 2, nothing written)");
  // clang-format on
  filter.Add(&options);
  AddStereoFusionOptions(&options, &fusion);
  if (!ParseCommandOptions("fusion", kSummary, options, argc, argv)) return 0;
  filter.Finish("fusion");
  fusion.echo_output = true;  // COLMAP's own progress ("Fusing image [i/N] ...")
  return FuseWorkspace(WorkspaceFusionOptions{workspace_path, geometric, filter.allow_partial, filter.filter, fusion});
}

}  // namespace

MVS_REGISTER_COMMAND("fusion", RunFusion, kSummary);

}  // namespace mvs
