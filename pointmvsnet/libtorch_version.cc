// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/libtorch_version.h"

#include <torch/version.h>  // macros only

namespace mvs {

std::string LibTorchVersion() {
  return std::to_string(TORCH_VERSION_MAJOR) + "." + std::to_string(TORCH_VERSION_MINOR) + "." +
         std::to_string(TORCH_VERSION_PATCH);
}

}  // namespace mvs
