// SPDX-License-Identifier: BSD-3-Clause
// The lines of `colmap_pointmvsnet --version` (version.h): this build, its LibTorch, the COLMAP it runs, the weights.
#include "colmap_plugin/commands/version.h"

#include "colmap_plugin/formats/file_digest.h"
#include "fusion_bridge/subprocess.h"
#include "pointmvsnet/libtorch_version.h"

#include <filesystem>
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

}  // namespace mvs
