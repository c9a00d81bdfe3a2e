// SPDX-License-Identifier: BSD-3-Clause
// A training sample at the size inference gives its images: what the samples of real workspaces need before a crop or
// a batch of another size. Uses the network's size rule (depth_estimator.h), so it lives beside the runs, not in the
// torch-free sample readers.
#pragma once

#include "pointmvsnet/training/trainer.h"

namespace mvs {

// Every view of `sample` at the size the network gives it under `max_image_size` (NetworkImageSize; the camera scaled
// as PrepareView scales it, colmap_plugin/formats/camera.h) and its label map (nearest) at the reference's new size.
void ScaleSampleToNetworkSize(TrainingSample* sample, int max_image_size);

}  // namespace mvs
