// SPDX-License-Identifier: BSD-3-Clause
// The LibTorch this build was compiled against, for `colmap_pointmvsnet version`, without LibTorch headers.
#pragma once

#include <string>

namespace mvs {

// "major.minor.patch", e.g. "1.13.1".
std::string LibTorchVersion();

}  // namespace mvs
