// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet version (also --version): its options, then VersionReport (version.h).
#include "colmap_plugin/commands/version.h"

#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/stereo/shipped_files.h"

#include <iostream>
#include <string>

namespace mvs {

namespace {

constexpr const char* kSummary = "prints this build's version, its LibTorch and COLMAP, and the default weights' hash";

int RunVersion(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string colmap_path = "colmap";
  std::string weights_path;  // empty: the shipped file (resolved at run time, so --help names no machine path)
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("colmap_path", po::value<std::string>(&colmap_path)->default_value(colmap_path),
       "the COLMAP executable the fusion runs (a path, or a name on PATH)")
      ("weights_path", po::value<std::string>(&weights_path)->default_value(weights_path),
       "weights to hash (empty = the shipped weights)");
  // clang-format on
  if (!ParseCommandOptions("version", kSummary, options, argc, argv)) return 0;
  if (weights_path.empty()) weights_path = ShippedWeightsPath();
  std::cout << VersionReport(colmap_path, weights_path);
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("version", RunVersion, kSummary);

}  // namespace mvs
