// SPDX-License-Identifier: BSD-3-Clause
// From InputView (OpenCV/Eigen) to network tensors: resizing to multiples of 8 under max_image_size with
// exactly scaled intrinsics, per-image normalisation, padding to multiples of 64.
#pragma once

#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/network/view_geometry.h"
#include "pointmvsnet/point_mvsnet.h"

#include <torch/torch.h>

#include <vector>

namespace mvs {

struct PreparedView {
  torch::Tensor image;        // (1, 3, Hp, Wp) normalised, zero padding
  CameraBatch camera;         // batch of one
  int width = 0, height = 0;  // resized content size (multiples of 8)
  int original_width = 0, original_height = 0;
};

PreparedView PrepareView(const InputView& view, int max_image_size, const torch::Device& device);
// A per-pixel map of the reference image (depth: nearest; mask) resized and padded like its view.
torch::Tensor PrepareMap(const cv::Mat& map, const PreparedView& view, bool nearest);
// Stacks samples (each [reference, sources...], same sizes) into one batch.
ModelInput BatchInput(const std::vector<std::vector<PreparedView>>& samples, const std::vector<double>& depth_min,
                      const std::vector<double>& depth_max);

}  // namespace mvs
