// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet geometric_filter: photometric -> geometric depth and normal maps, plus stereo/fusion.cfg.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/fusion_options.h"

#include <iostream>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "filter stereo/depth_maps/*.photometric.bin by confidence and multi-view consistency into *.geometric.bin "
    "(normals too) and write stereo/fusion.cfg";

int RunGeometricFilter(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string workspace_path;
  FilterCommandOptions filter;
  po::options_description options("Options");
  // clang-format off
  options.add_options()("workspace_path", po::value<std::string>(&workspace_path)->required(),
                        "COLMAP dense workspace (image_undistorter output)")(
      "allow_partial", po::value<bool>(&filter.allow_partial)->default_value(filter.allow_partial),
      "filter even when some views of patch-match.cfg have no depth maps (else exit 2, nothing written)");
  // clang-format on
  filter.Add(&options);
  if (!ParseCommandOptions("geometric_filter", kSummary, options, argc, argv)) return 0;
  filter.Finish("geometric_filter");
  return FilterWorkspace(workspace_path, filter.filter, filter.allow_partial);
}

}  // namespace

MVS_REGISTER_COMMAND("geometric_filter", RunGeometricFilter, kSummary);

}  // namespace mvs
