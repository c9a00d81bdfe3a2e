// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/network/view_geometry.h"

namespace mvs {

RelativePose RelativeTransform(const CameraBatch& reference, const CameraBatch& source) {
  const torch::Tensor R = torch::matmul(source.R, reference.R.transpose(1, 2));
  const torch::Tensor t = source.t.unsqueeze(2) - torch::matmul(R, reference.t.unsqueeze(2));
  return {R.to(torch::kFloat32), t.to(torch::kFloat32)};
}

torch::Tensor PixelRays(const torch::Tensor& K, double scale, int row_begin, int rows, int col_begin, int cols) {
  const auto options = torch::TensorOptions().dtype(torch::kFloat64).device(K.device());
  const torch::Tensor v = torch::arange(row_begin, row_begin + rows, options) / scale;
  const torch::Tensor u = torch::arange(col_begin, col_begin + cols, options) / scale;
  const std::vector<torch::Tensor> grid = torch::meshgrid({v, u}, "ij");
  const torch::Tensor pixels =
      torch::stack({grid[1].reshape(-1), grid[0].reshape(-1), torch::ones({rows * cols}, options)}, 0);
  return torch::matmul(torch::inverse(K), pixels.unsqueeze(0)).to(torch::kFloat32);
}

void ProjectPoints(const torch::Tensor& points, const RelativePose& pose, const torch::Tensor& K_source,
                   torch::Tensor* uv, torch::Tensor* z) {
  const torch::Tensor camera = torch::matmul(pose.R, points) + pose.t;
  const torch::Tensor homogeneous = torch::matmul(K_source.to(torch::kFloat32), camera);
  *z = homogeneous.narrow(1, 2, 1);
  // Points behind (or on) the camera get a far-away coordinate instead of a division by ~0.
  const torch::Tensor safe_z = torch::where(*z > 1e-12, *z, torch::full_like(*z, 1e-12));
  *uv = homogeneous.narrow(1, 0, 2) / safe_z;
}

torch::Tensor VisibilityMask(const torch::Tensor& uv, const torch::Tensor& z, const torch::Tensor& extent) {
  const torch::Tensor limit = (extent - 1).unsqueeze(2);  // (B, 2, 1)
  const torch::Tensor inside = (uv >= 0).logical_and(uv <= limit).all(1, /*keepdim=*/true);
  return inside.logical_and(z > 0).to(torch::kFloat32);
}

torch::Tensor SampleMap(const torch::Tensor& map, const torch::Tensor& uv, double map_scale) {
  const int64_t h = map.size(2), w = map.size(3);
  const torch::Tensor x = uv.narrow(1, 0, 1) * (map_scale * 2.0 / std::max<int64_t>(w - 1, 1)) - 1.0;
  const torch::Tensor y = uv.narrow(1, 1, 1) * (map_scale * 2.0 / std::max<int64_t>(h - 1, 1)) - 1.0;
  // Far-away points would overflow the sampler's index arithmetic: clamp them well outside the map.
  const torch::Tensor grid = torch::cat({x, y}, 1).clamp(-4.0, 4.0).permute({0, 2, 1}).unsqueeze(1);  // (B,1,N,2)
  namespace F = torch::nn::functional;
  const torch::Tensor sampled = F::grid_sample(
      map, grid, F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kZeros).align_corners(true));
  return sampled.squeeze(2);
}

void VarianceAccumulator::AddStreaming(const torch::Tensor& features, const torch::Tensor& mask) {
  const torch::Tensor visible = mask.defined() ? mask : torch::ones({1}, features.options());
  if (num_views_ == 0) {  // the reference
    reference_ = features;
    sum_ = features * visible;
    sum_squares_ = features * features * visible;
    count_ = visible.clone();
    ++num_views_;
    return;
  }
  torch::Tensor score = (features - reference_).pow(2).mean(1, /*keepdim=*/true);
  const torch::Tensor source_visible = visible.expand_as(score);
  score.masked_fill_(source_visible <= 0, -1.0);
  if (num_views_ == 1) {
    worst_ = features;
    worst_visible_ = source_visible.clone();
    worst_score_ = score;
    num_visible_ = source_visible.clone();
    ++num_views_;
    return;
  }
  // The new source becomes the worst where it differs more (ties keep the earlier, as argmax does); whichever
  // of the two is not the worst goes into the sums.
  const torch::Tensor replace = score > worst_score_;
  const torch::Tensor kept = torch::where(replace, worst_, features);
  const torch::Tensor kept_visible = torch::where(replace, worst_visible_, source_visible);
  sum_.addcmul_(kept, kept_visible);
  sum_squares_.addcmul_(kept * kept, kept_visible);
  count_ = count_ + kept_visible;
  worst_ = torch::where(replace, features, worst_);
  worst_visible_ = torch::where(replace, source_visible, worst_visible_);
  worst_score_ = torch::where(replace, score, worst_score_);
  num_visible_.add_(source_visible);
  ++num_views_;
}

torch::Tensor VarianceAccumulator::StreamingVariance() const {
  torch::Tensor sum = sum_, sum_squares = sum_squares_, count = count_;
  if (worst_.defined()) {
    // The worst source counts where it may not be left out: two sources or fewer in all, or at most two visible.
    const torch::Tensor keep_worst =
        num_views_ <= 3 ? worst_visible_ : worst_visible_ * (num_visible_ <= 2.5).to(worst_visible_.dtype());
    sum = sum + worst_ * keep_worst;
    sum_squares = sum_squares + worst_ * worst_ * keep_worst;
    count = count + keep_worst;
  }
  count = count.clamp_min(1.0);
  const torch::Tensor mean = sum / count;
  return (sum_squares / count - mean * mean).clamp_min(0.0);
}

void VarianceAccumulator::Add(const torch::Tensor& features, const torch::Tensor& mask) {
  if (streaming_) {
    AddStreaming(features, mask);
    return;
  }
  if (drop_worst_sources_ > 0) {
    samples_.push_back(features);
    masks_.push_back(mask.defined() ? mask : torch::ones({1}, features.options()));
    ++num_views_;
    return;
  }
  torch::Tensor weighted = features, squares = features * features;
  if (visibility_aware_ && mask.defined()) {
    weighted = features * mask;
    squares = squares * mask;
  }
  torch::Tensor count = visibility_aware_ && mask.defined() ? mask : torch::ones({1}, features.options());
  if (num_views_ == 0) {
    sum_ = weighted.clone();
    sum_squares_ = squares;
    count_ = count.clone();
  } else if (!torch::GradMode::is_enabled()) {  // inference: accumulate in place, one volume less
    sum_.add_(weighted);
    sum_squares_.add_(squares);
    count_ = count_.dim() == count.dim() && count_.sizes() == count.sizes() ? count_.add_(count) : count_ + count;
  } else {
    sum_ = sum_ + weighted;
    sum_squares_ = sum_squares_ + squares;
    count_ = count_ + count;
  }
  ++num_views_;
}

torch::Tensor VarianceAccumulator::VarianceWithoutWorstSources() const {
  const torch::Tensor& reference = samples_[0];
  torch::Tensor mask;  // (S, B, 1, ...): 1 where a source's sample counts
  {
    // Which source to leave out needs no gradient; under autograd its graph would keep a volume per source.
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> differences, visible;
    for (size_t v = 1; v < samples_.size(); ++v) {
      differences.push_back((samples_[v] - reference).pow(2).mean(1, /*keepdim=*/true));
      visible.push_back(masks_[v].expand_as(differences.back()));
    }
    const torch::Tensor difference = torch::stack(differences);
    mask = torch::stack(visible).clone();
    for (int k = 0; k < drop_worst_sources_; ++k) {
      // The worst visible source of each sample, left out where more than two visible sources remain: with two,
      // leaving one out would turn every sample into two-view matching, which is far more ambiguous.
      const torch::Tensor worst = difference.masked_fill(mask <= 0, -1.0).argmax(0, /*keepdim=*/true);
      const torch::Tensor droppable = (mask.sum(0, true) > 2.5).to(mask.dtype());
      mask = mask - torch::zeros_like(mask).scatter_(0, worst, 1.0) * mask * droppable;
    }
  }
  const torch::Tensor reference_mask = masks_[0].expand_as(mask[0]);  // 0 only in the padding
  torch::Tensor sum = reference * reference_mask, sum_squares = reference * reference * reference_mask,
                count = reference_mask;
  for (size_t v = 1; v < samples_.size(); ++v) {
    const torch::Tensor weighted = samples_[v] * mask[v - 1];
    sum = sum + weighted;
    sum_squares = sum_squares + weighted * samples_[v];
    count = count + mask[v - 1];
  }
  count = count.clamp_min(1.0);
  const torch::Tensor mean = sum / count;
  return (sum_squares / count - mean * mean).clamp_min(0.0);
}

torch::Tensor VarianceAccumulator::Variance() const {
  if (streaming_) return StreamingVariance();
  if (drop_worst_sources_ > 0) {
    if (samples_.size() > 3) return VarianceWithoutWorstSources();
    VarianceAccumulator plain(visibility_aware_);  // two sources or fewer: nothing to leave out
    for (size_t v = 0; v < samples_.size(); ++v) plain.Add(samples_[v], masks_[v]);
    return plain.Variance();
  }
  const torch::Tensor count = count_.clamp_min(1.0);
  const torch::Tensor mean = sum_ / count;
  return (sum_squares_ / count - mean * mean).clamp_min(0.0);
}

}  // namespace mvs
