// SPDX-License-Identifier: BSD-3-Clause
// Building blocks shared by the network modules: convolution + normalisation + ReLU in 1, 2 and 3
// dimensions, the authors' initialisation, and a multiply-accumulate counter for the benchmark.
#pragma once

#include "pointmvsnet/network_config.h"

#include <torch/torch.h>

#include <cstdint>
#include <stdexcept>

namespace mvs {

// Multiply-accumulates of the convolutions run on this thread since the last Reset (the benchmark reads
// it per stage). Only the learned layers are counted; sampling and the kNN are not MACs.
struct MacCounter {
  static int64_t& Value() {
    thread_local int64_t value = 0;
    return value;
  }
  static void Add(int64_t macs) { Value() += macs; }
  static void Reset() { Value() = 0; }
};

// BatchNorm (1d/2d/3d by `dims`) or GroupNorm, as the configuration asks.
inline torch::nn::AnyModule MakeNorm(Normalization normalization, int channels, int dims) {
  if (normalization == Normalization::kGroupNorm) {
    const int groups = channels % 8 == 0 ? std::max(1, channels / 8) : 1;
    return torch::nn::AnyModule(torch::nn::GroupNorm(torch::nn::GroupNormOptions(groups, channels)));
  }
  if (dims == 1) return torch::nn::AnyModule(torch::nn::BatchNorm1d(channels));
  if (dims == 2) return torch::nn::AnyModule(torch::nn::BatchNorm2d(channels));
  return torch::nn::AnyModule(torch::nn::BatchNorm3d(channels));
}

// An eval-mode batch norm (1-D or 2-D) as the per-channel affine map y = scale x + shift; false for other
// normalisations, which inference keeps as modules.
inline bool FoldBatchNorm(const torch::nn::AnyModule& norm, torch::Tensor* scale, torch::Tensor* shift) {
  auto fold = [&](const auto& bn) {
    *scale = bn->weight / torch::sqrt(bn->running_var + bn->options.eps());
    *shift = bn->bias - bn->running_mean * *scale;
    return true;
  };
  if (auto bn = std::dynamic_pointer_cast<torch::nn::BatchNorm1dImpl>(norm.ptr())) return fold(bn);
  if (auto bn = std::dynamic_pointer_cast<torch::nn::BatchNorm2dImpl>(norm.ptr())) return fold(bn);
  return false;
}

// Conv2d without bias -> norm -> ReLU ("CBR"); `relu` = false and `norm` = false give a plain conv.
class Conv2dBlockImpl : public torch::nn::Module {
 public:
  Conv2dBlockImpl(int in, int out, int kernel, int stride, Normalization normalization, bool norm_relu = true)
      : norm_relu_(norm_relu) {
    conv_ = register_module(
        "conv",
        torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, kernel).stride(stride).padding(kernel / 2).bias(false)));
    if (norm_relu_) {
      norm_ = MakeNorm(normalization, out, 2);
      register_module("bn", norm_.ptr());
    }
  }
  torch::Tensor forward(const torch::Tensor& x) {
    torch::Tensor y = conv_->forward(x);
    MacCounter::Add(y.numel() / y.size(1) * conv_->weight.numel());
    if (!norm_relu_) return y;
    return torch::relu(norm_.forward(y));
  }

 private:
  bool norm_relu_;
  torch::nn::Conv2d conv_{nullptr};
  torch::nn::AnyModule norm_;
};
TORCH_MODULE(Conv2dBlock);

// 1x1 Conv1d without bias -> norm -> ReLU: the shared MLP of the flow head.
class Conv1dBlockImpl : public torch::nn::Module {
 public:
  Conv1dBlockImpl(int in, int out, Normalization normalization) {
    conv_ = register_module("conv", torch::nn::Conv1d(torch::nn::Conv1dOptions(in, out, 1).bias(false)));
    {
      norm_ = MakeNorm(normalization, out, 1);
      register_module("bn", norm_.ptr());
    }
  }
  torch::Tensor forward(const torch::Tensor& x) {
    torch::Tensor y = conv_->forward(x);
    MacCounter::Add(y.numel() / y.size(1) * conv_->weight.numel());
    return torch::relu(norm_.forward(y));
  }
  // Inference with batch norm, point-major: x (M, in) -> (M, out), the conv and the folded norm in one matrix
  // product (no (C, N) layout, no separate norm pass).
  torch::Tensor ForwardPointMajor(const torch::Tensor& x) {
    torch::Tensor scale, shift;
    if (!FoldBatchNorm(norm_, &scale, &shift)) throw std::logic_error("Conv1dBlock: point-major needs batch norm");
    MacCounter::Add(x.size(0) * conv_->weight.numel());
    const torch::Tensor weight = (conv_->weight.squeeze(2) * scale.unsqueeze(1)).to(x.scalar_type());
    return torch::addmm(shift.to(x.scalar_type()), x, weight.t()).relu_();
  }

 private:
  torch::nn::Conv1d conv_{nullptr};
  torch::nn::AnyModule norm_;
};
TORCH_MODULE(Conv1dBlock);

// Conv3d (k3 p1, no bias) or its transpose (k3 s2 p1 output_padding 1) -> norm -> ReLU.
class Conv3dBlockImpl : public torch::nn::Module {
 public:
  Conv3dBlockImpl(int in, int out, int stride, bool transposed, Normalization normalization, bool norm_relu = true)
      : transposed_(transposed), norm_relu_(norm_relu) {
    if (transposed_) {
      deconv_ = register_module(
          "conv",
          torch::nn::ConvTranspose3d(
              torch::nn::ConvTranspose3dOptions(in, out, 3).stride(2).padding(1).output_padding(1).bias(false)));
    } else {
      conv_ = register_module(
          "conv", torch::nn::Conv3d(torch::nn::Conv3dOptions(in, out, 3).stride(stride).padding(1).bias(false)));
    }
    if (norm_relu_) {
      norm_ = MakeNorm(normalization, out, 3);
      register_module("bn", norm_.ptr());
    }
  }
  torch::Tensor forward(const torch::Tensor& x) {
    torch::Tensor y;
    if (transposed_) {
      y = deconv_->forward(x);
      MacCounter::Add(x.numel() / x.size(1) * deconv_->weight.numel());
    } else {
      y = conv_->forward(x);
      MacCounter::Add(y.numel() / y.size(1) * conv_->weight.numel());
    }
    if (!norm_relu_) return y;
    return torch::relu(norm_.forward(y));
  }

 private:
  bool transposed_, norm_relu_;
  torch::nn::Conv3d conv_{nullptr};
  torch::nn::ConvTranspose3d deconv_{nullptr};
  torch::nn::AnyModule norm_;
};
TORCH_MODULE(Conv3dBlock);

// The authors' initialisation: Xavier-uniform convolution weights, zero biases, BN weight 1 and bias 0.
inline void InitializeWeights(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (auto& item : module.named_parameters(/*recurse=*/true)) {
    const std::string& name = item.key();
    torch::Tensor& p = item.value();
    const bool is_norm = name.find("bn.") != std::string::npos || name.find("norm") != std::string::npos;
    if (is_norm) {
      if (name.size() >= 6 && name.compare(name.size() - 6, 6, "weight") == 0)
        p.fill_(1.0);
      else
        p.zero_();
    } else if (p.dim() >= 2) {
      torch::nn::init::xavier_uniform_(p);
    } else {
      p.zero_();
    }
  }
}

// True for parameters of normalisation layers (excluded from weight decay).
inline bool IsNormParameter(const std::string& name) {
  return name.find("bn.") != std::string::npos || name.find("norm") != std::string::npos;
}

}  // namespace mvs
