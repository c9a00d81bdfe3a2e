// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/shipped_files.h"

#include <filesystem>
#include <system_error>

namespace mvs {
namespace {

namespace fs = std::filesystem;

fs::path ThisExecutable() {
  std::error_code error;
  const fs::path executable = fs::read_symlink("/proc/self/exe", error);
  return error ? fs::path() : executable;
}

// <prefix>/share/colmap_pointmvsnet when this executable is <prefix>/bin/colmap_pointmvsnet.
fs::path InstalledShareFolder() {
  const fs::path executable = ThisExecutable();
  if (executable.empty()) return {};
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

std::string ProductBinaryPath() {
  const fs::path executable = ThisExecutable();
  // The build tree: this is build/pointmvsnet/research/commands/colmap_pointmvsnet_research.
  const fs::path built = executable.parent_path() / "../../../colmap_plugin/commands/colmap_pointmvsnet";
  if (!executable.empty() && fs::exists(built)) return fs::weakly_canonical(built).string();
  return (executable.parent_path() / "colmap_pointmvsnet").string();
}

std::string DefaultTumPairsPath() {
  return (fs::path(MVS_SOURCE_DIR).parent_path() / "shared" / "data" / "tum-rgbd-pairs").string();
}

}  // namespace mvs
