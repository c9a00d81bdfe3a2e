// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet version (also --version): see version.h.
#include "colmap_plugin/commands/version.h"

#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/stereo/shipped_files.h"
#include "fusion_bridge/subprocess.h"
#include "pointmvsnet/libtorch_version.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace mvs {

std::string ColmapVersionLine(const std::string& colmap_path) {
  try {
    const SubprocessResult run = RunSubprocess({colmap_path, "help"});
    std::istringstream lines(run.output);
    std::string line;
    while (std::getline(lines, line)) {
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      if (run.Succeeded() && line.rfind("COLMAP", 0) == 0) return line;
    }
  } catch (const std::runtime_error&) {
    // not found or not executable: said below
  }
  return "not found (" + colmap_path + ")";
}

std::string VersionReport(const std::string& colmap_path, const std::string& weights_path) {
  std::ostringstream out;
  out << "colmap_pointmvsnet " << MVS_VERSION << " (BSD-3-Clause)\n"
      << "LibTorch " << LibTorchVersion() << " (built against)\n"
      << "COLMAP: " << ColmapVersionLine(colmap_path) << "\n";
  if (std::filesystem::is_regular_file(weights_path)) {
    out << "weights: " << weights_path << " sha256 " << FileSha256(weights_path) << "\n";
  } else {
    out << "weights: " << weights_path << " missing\n";
  }
  return out.str();
}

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
