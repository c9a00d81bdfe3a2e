// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/network/feature_net.h"

namespace mvs {

torch::Tensor NormalizeImage(const torch::Tensor& image, int valid_width, int valid_height) {
  using torch::indexing::Slice;
  const torch::Tensor content = image.index({Slice(), Slice(), Slice(0, valid_height), Slice(0, valid_width)});
  const torch::Tensor mean = content.mean({2, 3}, /*keepdim=*/true);
  const torch::Tensor std = content.std({2, 3}, /*unbiased=*/false, /*keepdim=*/true);
  torch::Tensor normalized = torch::zeros_like(image);
  normalized.index_put_({Slice(), Slice(), Slice(0, valid_height), Slice(0, valid_width)},
                        (content - mean) / (std + 1e-7));
  return normalized;
}

FeatureNetImpl::FeatureNetImpl(Normalization n) {
  conv0_ = register_module("conv0", torch::nn::Sequential(Conv2dBlock(3, 8, 3, 1, n), Conv2dBlock(8, 8, 3, 1, n)));
  conv1_ = register_module("conv1", torch::nn::Sequential(Conv2dBlock(8, 16, 5, 2, n), Conv2dBlock(16, 16, 3, 1, n),
                                                          Conv2dBlock(16, 16, 3, 1, n)));
  conv2_ = register_module("conv2", torch::nn::Sequential(Conv2dBlock(16, 32, 5, 2, n), Conv2dBlock(32, 32, 3, 1, n),
                                                          Conv2dBlock(32, 32, 3, 1, n)));
  conv3_ = register_module("conv3", torch::nn::Sequential(Conv2dBlock(32, 64, 5, 2, n), Conv2dBlock(64, 64, 3, 1, n),
                                                          Conv2dBlock(64, 64, 3, 1, n, /*norm_relu=*/false)));
}

std::vector<torch::Tensor> FeatureNetImpl::forward(const torch::Tensor& image) {
  torch::Tensor x0 = conv0_->forward(image);
  torch::Tensor x1 = conv1_->forward(x0);
  torch::Tensor x2 = conv2_->forward(x1);
  torch::Tensor x3 = conv3_->forward(x2);
  return {x1, x2, x3};
}

}  // namespace mvs
