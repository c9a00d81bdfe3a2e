// SPDX-License-Identifier: BSD-3-Clause
// What a bug report needs: this build's version, the LibTorch it was built against, the COLMAP binary it runs
// for fusion, and the default weights' SHA-256 (comparable with `sha256sum`).
#pragma once

#include "colmap_plugin/formats/file_digest.h"

#include <string>

namespace mvs {

// The first line of `<colmap_path> help` ("COLMAP 3.8 -- ..."), or "not found (<colmap_path>)".
std::string ColmapVersionLine(const std::string& colmap_path);

// The lines `colmap_pointmvsnet --version` prints.
std::string VersionReport(const std::string& colmap_path, const std::string& weights_path);

}  // namespace mvs
