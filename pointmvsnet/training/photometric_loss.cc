// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/photometric_loss.h"

#include "pointmvsnet/network/view_geometry.h"

#include <cmath>
#include <stdexcept>

namespace mvs {

void PhotometricLossOptions::Check() const {
  if (!(ssim_weight >= 0 && ssim_weight <= 1))
    throw std::invalid_argument("photometric loss: ssim_weight must be in [0, 1]");
  if (!(smoothness_weight >= 0)) throw std::invalid_argument("photometric loss: smoothness_weight must be >= 0");
}

namespace {

namespace F = torch::nn::functional;

// A centred box filter of the stage's footprint (2r + 1 pixels, r = half the decimation): no shift, so the
// samples of a filtered image stay where the rays hit it.
torch::Tensor BoxFilter(const torch::Tensor& image, double scale) {
  const int radius = static_cast<int>(std::lround(1.0 / scale)) / 2;
  if (radius < 1) return image;
  return F::avg_pool2d(image,
                       F::AvgPool2dFuncOptions(2 * radius + 1).stride(1).padding(radius).count_include_pad(false));
}

// SSIM over 3x3 windows (reflection at the border), per channel: (B, C, h, w). The images are normalised (about
// unit variance), so the constants are those of [0, 1] images scaled by 4.
torch::Tensor Ssim(const torch::Tensor& x, const torch::Tensor& y) {
  const double c1 = std::pow(0.01 * 4, 2), c2 = std::pow(0.03 * 4, 2);
  const auto pool = [](const torch::Tensor& t) {
    return F::avg_pool2d(F::pad(t, F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReflect)),
                         F::AvgPool2dFuncOptions(3).stride(1));
  };
  const torch::Tensor mx = pool(x), my = pool(y);
  const torch::Tensor sx = pool(x * x) - mx * mx, sy = pool(y * y) - my * my, sxy = pool(x * y) - mx * my;
  const torch::Tensor ssim = ((2 * mx * my + c1) * (2 * sxy + c2)) / ((mx * mx + my * my + c1) * (sx + sy + c2));
  return ssim.clamp(-1, 1);
}

}  // namespace

PhotometricLossTerms PhotometricLoss(const torch::Tensor& depth, double scale, const ModelInput& input,
                                     const PhotometricLossOptions& options) {
  options.Check();
  if (input.images.size() < 2) throw std::invalid_argument("photometric loss: needs at least one source view");
  const int64_t b = depth.size(0), h = depth.size(2), w = depth.size(3), n = h * w;
  const CameraBatch& reference = input.cameras[0];
  const torch::Tensor rays = PixelRays(reference.K, scale, 0, static_cast<int>(h), 0, static_cast<int>(w));
  const torch::Tensor points = rays * depth.reshape({b, 1, n});
  const auto float_options = depth.options();

  // The reference at the rays' pixels, through the same sampler as the sources.
  RelativePose identity{torch::eye(3, float_options).expand({b, 3, 3}), torch::zeros({b, 3, 1}, float_options)};
  torch::Tensor uv_ref, z_ref;
  ProjectPoints(points, identity, reference.K, &uv_ref, &z_ref);
  const torch::Tensor inside = VisibilityMask(uv_ref, z_ref, reference.extent).reshape({b, 1, h, w}) > 0;
  const torch::Tensor ref = SampleMap(BoxFilter(input.images[0], scale), uv_ref, 1.0).reshape({b, -1, h, w});

  constexpr double kUnseen = 1e3;
  std::vector<torch::Tensor> errors;
  for (size_t j = 1; j < input.images.size(); ++j) {
    const RelativePose pose = RelativeTransform(reference, input.cameras[j]);
    torch::Tensor uv, z;
    ProjectPoints(points, pose, input.cameras[j].K, &uv, &z);
    const torch::Tensor seen = VisibilityMask(uv, z, input.cameras[j].extent).reshape({b, 1, h, w}) > 0;
    const torch::Tensor warped = SampleMap(BoxFilter(input.images[j], scale), uv, 1.0).reshape({b, -1, h, w});
    const torch::Tensor l1 = (ref - warped).abs().mean(1, /*keepdim=*/true);
    const torch::Tensor dissimilarity = ((1 - Ssim(ref, warped)) / 2).mean(1, /*keepdim=*/true);
    const torch::Tensor error = options.ssim_weight * dissimilarity + (1 - options.ssim_weight) * l1;
    errors.push_back(torch::where(seen, error, torch::full_like(error, kUnseen)));
  }
  const torch::Tensor best = std::get<0>(torch::cat(errors, 1).min(1, /*keepdim=*/true));
  const torch::Tensor valid = inside & (best < kUnseen / 2);

  PhotometricLossTerms terms;
  const int64_t num_valid = valid.sum().item<int64_t>();
  terms.seen_fraction = static_cast<double>(num_valid) / static_cast<double>(b * n);
  terms.photometric = num_valid > 0 ? best.masked_select(valid).mean() : torch::zeros({}, float_options);

  // Edge-aware smoothness of the mean-normalised inverse depth (scale-free), weighted down across image edges.
  const torch::Tensor inverse = 1.0 / depth.clamp_min(1e-6);
  const torch::Tensor normalised = inverse / (inverse.mean({2, 3}, /*keepdim=*/true) + 1e-7);
  using torch::indexing::Slice;
  const torch::Tensor dx = (normalised.index({Slice(), Slice(), Slice(), Slice(1, torch::indexing::None)}) -
                            normalised.index({Slice(), Slice(), Slice(), Slice(torch::indexing::None, -1)}))
                               .abs();
  const torch::Tensor dy = (normalised.index({Slice(), Slice(), Slice(1, torch::indexing::None), Slice()}) -
                            normalised.index({Slice(), Slice(), Slice(torch::indexing::None, -1), Slice()}))
                               .abs();
  const torch::Tensor ix = (ref.index({Slice(), Slice(), Slice(), Slice(1, torch::indexing::None)}) -
                            ref.index({Slice(), Slice(), Slice(), Slice(torch::indexing::None, -1)}))
                               .abs()
                               .mean(1, true);
  const torch::Tensor iy = (ref.index({Slice(), Slice(), Slice(1, torch::indexing::None), Slice()}) -
                            ref.index({Slice(), Slice(), Slice(torch::indexing::None, -1), Slice()}))
                               .abs()
                               .mean(1, true);
  terms.smoothness = (dx * torch::exp(-ix)).mean() + (dy * torch::exp(-iy)).mean();
  terms.total = terms.photometric + options.smoothness_weight * terms.smoothness;
  return terms;
}

}  // namespace mvs
