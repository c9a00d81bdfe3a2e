// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet import_depth_maps: takes depth maps from elsewhere (ground truth of a rendered scene,
// another MVS tool) into a workspace as COLMAP photometric maps with normals, so that the filters and
// `colmap stereo_fusion` run on them unchanged.
#include "colmap_plugin/stereo/import_depth_maps.h"
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/formats/workspace.h"
#include "fusion_bridge/normals.h"

#include <iostream>
#include <string>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "write <input_path>/<name>.bin depth maps as stereo/{depth,normal}_maps/<name>.photometric.bin";

int RunImportDepthMaps(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string workspace_path, input_path;
  bool overwrite = true;
  NormalMapOptions normals;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("workspace_path", po::value<std::string>(&workspace_path)->required(), "COLMAP dense workspace")
      ("input_path", po::value<std::string>(&input_path)->required(),
       "folder with one depth map <name>.bin per image (COLMAP matrix format, camera z, 0 = invalid)")
      ("overwrite", po::value<bool>(&overwrite)->default_value(overwrite), "replace existing photometric maps")
      ("NormalMap.window_radius", po::value<int>(&normals.window_radius)->default_value(normals.window_radius),
       "normals are plane fits over (2 r + 1)^2 pixels")
      ("NormalMap.window_step", po::value<int>(&normals.window_step)->default_value(normals.window_step),
       "every window_step-th row and column of the window enters the fit")
      ("NormalMap.max_relative_depth_difference",
       DoubleValue(&normals.max_relative_depth_difference),
       "neighbours beyond this relative depth jump are not used for normals");
  // clang-format on
  if (!ParseCommandOptions("import_depth_maps", kSummary, options, argc, argv)) return 0;
  normals.Check();
  const Workspace workspace(workspace_path, /*check_images=*/false);
  const int written = ImportDepthMaps(workspace, input_path, overwrite, normals);
  std::cout << "Imported " << written << " depth maps from " << input_path << std::endl;
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("import_depth_maps", RunImportDepthMaps, kSummary);

}  // namespace mvs
