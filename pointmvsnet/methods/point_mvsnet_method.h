// SPDX-License-Identifier: BSD-3-Clause
// The network as a stereo method, registered as "point_mvsnet" (depth_method.h): Point-MVSNet through LibTorch
// (depth_estimator.h).
#pragma once

#include "pointmvsnet/depth_estimator.h"

#include <string>

namespace mvs {

// The point_mvsnet method's options group (depth_method.h).
struct PointMVSNetMethodOptions {
  DepthEstimatorOptions network;  // inference (max_image_size and the working resolution included)
  std::string weights_path;       // the weights file
};

}  // namespace mvs
