// SPDX-License-Identifier: BSD-3-Clause
// The image feature network (spec section 1): a CBR pyramid at 1/2, 1/4 and 1/8 with 16, 32, 64 channels.
#pragma once

#include "pointmvsnet/network/layers.h"

#include <torch/torch.h>

#include <vector>

namespace mvs {

// (x - mean) / (std + 1e-7) per image and channel, statistics over the pixels inside `valid_size`
// (width, height) only, so that padding does not shift them; padding is set to zero afterwards.
torch::Tensor NormalizeImage(const torch::Tensor& image, int valid_width, int valid_height);

class FeatureNetImpl : public torch::nn::Module {
 public:
  explicit FeatureNetImpl(Normalization normalization);
  // image (B, 3, H, W) with H, W multiples of 8 -> [1/2 (16 ch), 1/4 (32 ch), 1/8 (64 ch)].
  std::vector<torch::Tensor> forward(const torch::Tensor& image);

 private:
  torch::nn::Sequential conv0_, conv1_, conv2_, conv3_;
};
TORCH_MODULE(FeatureNet);

}  // namespace mvs
