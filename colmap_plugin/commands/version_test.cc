// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/commands/version.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <unistd.h>

namespace mvs {
namespace {

namespace fs = std::filesystem;

fs::path WriteFile(const std::string& name, const std::string& bytes) {
  const fs::path path = fs::temp_directory_path() / ("version_test_" + std::to_string(::getpid()) + name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(Version, ReportNamesColmapTorchAndTheWeightsHash) {
  const fs::path weights = WriteFile("weights", "abc");
  const std::string report = VersionReport("colmap", weights.string());
  EXPECT_EQ(report.rfind("colmap_pointmvsnet ", 0), 0u) << report;
  EXPECT_NE(report.find("\nLibTorch 1."), std::string::npos) << report;
  EXPECT_NE(report.find("\nCOLMAP: COLMAP 3."), std::string::npos) << report;  // the real binary on PATH
  EXPECT_NE(report.find("weights: " + weights.string() +
                        " sha256 ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad\n"),
            std::string::npos)
      << report;
  fs::remove(weights);
  const std::string missing = VersionReport("/nonexistent/bin/colmap", weights.string());
  EXPECT_NE(missing.find("COLMAP: not found (/nonexistent/bin/colmap)"), std::string::npos) << missing;
  EXPECT_NE(missing.find("weights: " + weights.string() + " missing"), std::string::npos) << missing;
}

}  // namespace
}  // namespace mvs
