// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/shipped_files.h"

#include <filesystem>
#include <system_error>

namespace mvs {
namespace {

namespace fs = std::filesystem;

// <prefix>/share/colmap_pointmvsnet when this executable is <prefix>/bin/colmap_pointmvsnet.
fs::path InstalledShareFolder() {
  std::error_code error;
  const fs::path executable = fs::read_symlink("/proc/self/exe", error);
  if (error) return {};
  return executable.parent_path().parent_path() / "share" / "colmap_pointmvsnet";
}

}  // namespace

std::string ShippedWeightsPath() {
  const fs::path installed = InstalledShareFolder() / "weights" / "point_mvsnet.weights";
  if (!installed.empty() && fs::exists(installed)) return installed.string();
  const fs::path source = fs::path(MVS_SOURCE_DIR) / "weights" / "point_mvsnet.weights";
  if (fs::exists(source)) return source.string();
  return installed.string();
}

std::string ShippedScriptPath(const std::string& name) {
  const fs::path installed = InstalledShareFolder() / "scripts" / name;
  if (!InstalledShareFolder().empty() && fs::exists(installed)) return installed.string();
  return (fs::path(MVS_SOURCE_DIR) / "scripts" / name).string();
}

std::string DefaultTumPairsPath() {
  return (fs::path(MVS_SOURCE_DIR).parent_path() / "shared" / "data" / "tum-rgbd-pairs").string();
}

}  // namespace mvs
