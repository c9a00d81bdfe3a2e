// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet_research import_middlebury: its options, then ImportMiddleburyScene
// (pointmvsnet/research/middlebury_scene.h).
#include "colmap_plugin/commands/command.h"
#include "pointmvsnet/research/middlebury_scene.h"

#include <iostream>
#include <string>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "a Middlebury multi-view folder (images, <name>_par.txt) as a scene folder with its known poses (images/, sparse/)";

int RunImportMiddlebury(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string input_path, output_path;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("input_path", po::value<std::string>(&input_path)->required(),
       "the Middlebury folder (e.g. middlebury-temple-sparse-ring)")
      ("output_path", po::value<std::string>(&output_path)->required(),
       "the scene folder to write (images/, sparse/ as COLMAP text, no 3D points)");
  // clang-format on
  if (!ParseCommandOptions("import_middlebury", kSummary, options, argc, argv)) return 0;
  const MiddleburyScene scene = ImportMiddleburyScene(input_path, output_path);
  std::cout << "Wrote " << output_path << ": " << scene.num_images << " images, " << scene.width << "x" << scene.height
            << ", one PINHOLE camera" << std::endl;
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("import_middlebury", RunImportMiddlebury, kSummary);

}  // namespace mvs
