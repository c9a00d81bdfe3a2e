// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet fusion: normals (if missing), the filters, then `colmap stereo_fusion` with defaults for
// few-view learned depth.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/fusion_options.h"
#include "fusion_bridge/normals.h"

#include <filesystem>
#include <iomanip>
#include <iostream>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "fuse the depth maps into a point cloud: normals, photometric + geometric filter, colmap stereo_fusion";

namespace fs = std::filesystem;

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
  fusion.workspace_path = workspace_path;
  if (fusion.output_path.empty()) fusion.output_path = (fs::path(workspace_path) / "fused.ply").string();
  fusion.echo_output = true;  // COLMAP's own progress ("Fusing image [i/N] ...")
  fusion.Check();

  CheckColmapRuns(fusion.colmap_path);        // before the filter rewrites any map
  const Workspace workspace(workspace_path);  // fusion reads the images for colours: check they exist
  if (!CheckEveryViewHasMaps(workspace, filter.filter.input_type, filter.allow_partial)) return 2;
  std::cout << "\n==============================================================================\n"
            << (geometric ? "Geometric filter" : "Normal maps") << "\n"
            << "==============================================================================\n";
  if (geometric) {
    PrintGeometricFilterSummary(GeometricFilter(workspace, filter.filter));
    fusion.input_type = filter.filter.output_type;
  } else {
    fusion.input_type = filter.filter.input_type;
    const int written = WriteMissingNormalMaps(workspace, fusion.input_type, filter.filter.normals);
    std::cout << "Computed " << written << " missing normal maps" << std::endl;
  }
  const std::vector<std::string> fused = WriteWorkspaceFusionConfig(workspace, fusion.input_type);
  std::cout << "Wrote " << workspace.FusionConfigPath() << " (" << fused.size() << " images)" << std::endl;

  std::cout << "\n==============================================================================\n"
               "Stereo fusion (colmap stereo_fusion)\n"
               "==============================================================================\n";
  const StereoFusionResult result = RunColmapStereoFusion(fusion);
  std::cout << "Fused " << result.num_points << " points into " << fusion.output_path << " in " << std::fixed
            << std::setprecision(1) << result.seconds << " s" << std::defaultfloat << std::endl;
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("fusion", RunFusion, kSummary);

}  // namespace mvs
