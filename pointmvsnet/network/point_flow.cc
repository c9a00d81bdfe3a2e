// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/network/point_flow.h"

#include "pointmvsnet/network/cpu_clones.h"
#include "pointmvsnet/network/fused_variance.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mvs {

using torch::indexing::Slice;

namespace {

// The kNN of the points of rows [row_begin, row_end) of the (B P R) x C grid. Per row, the distances to each
// window offset are computed for the whole row at once (contiguous, so they vectorise); then per point the k
// nearest are kept by sorted insertion in (distance, index) order, the order sorting the pairs would give.
MVS_CPU_CLONES void KnnRows(const float* data, int64_t P, int64_t R, int64_t C, int k, int radius, int64_t row_begin,
                            int64_t row_end, bool batch_global, int64_t* out) {
  const int64_t N = P * R * C, width = 2 * radius + 1;
  std::vector<float> distances(width * width * width * C);
  std::vector<int64_t> offset_base(width * width * width), offset_shift(width * width * width);
  std::vector<float> best_distance(k);
  std::vector<int64_t> best_index(k);
  for (int64_t row = row_begin; row < row_end; ++row) {
    const int64_t b = row / (P * R), p = (row / R) % P, r = row % R;
    const float* x = data + b * 3 * N;
    const float *X = x, *Y = x + N, *Z = x + 2 * N;
    const int64_t n0 = (p * R + r) * C;
    int64_t num_offsets = 0;
    for (int64_t p2 = std::max<int64_t>(0, p - radius); p2 <= std::min<int64_t>(P - 1, p + radius); ++p2)
      for (int64_t r2 = std::max<int64_t>(0, r - radius); r2 <= std::min<int64_t>(R - 1, r + radius); ++r2)
        for (int64_t shift = -radius; shift <= radius; ++shift) {
          const int64_t m0 = (p2 * R + r2) * C + shift;  // the candidate of point q is m0 + q
          float* d = distances.data() + num_offsets * C;
          const int64_t q_begin = std::max<int64_t>(0, -shift), q_end = std::min<int64_t>(C, C - shift);
          for (int64_t q = q_begin; q < q_end; ++q) {
            const float dx = X[m0 + q] - X[n0 + q], dy = Y[m0 + q] - Y[n0 + q], dz = Z[m0 + q] - Z[n0 + q];
            d[q] = dx * dx + dy * dy + dz * dz;
          }
          offset_base[num_offsets] = m0;
          offset_shift[num_offsets] = shift;
          ++num_offsets;
        }
    for (int64_t q = 0; q < C; ++q) {
      int filled = 0;
      for (int64_t o = 0; o < num_offsets; ++o) {
        const int64_t q2 = q + offset_shift[o];
        if (q2 < 0 || q2 >= C) continue;  // outside the grid
        const float d = distances[o * C + q];
        const int64_t m = offset_base[o] + q;
        // (d, m) before the pair in `slot`, in lexicographic order.
        const auto before = [&](int slot) {
          return d < best_distance[slot] || (d == best_distance[slot] && m < best_index[slot]);
        };
        if (filled == k && !before(k - 1)) continue;
        int slot = filled < k ? filled++ : k - 1;
        while (slot > 0 && before(slot - 1)) {
          best_distance[slot] = best_distance[slot - 1];
          best_index[slot] = best_index[slot - 1];
          --slot;
        }
        best_distance[slot] = d;
        best_index[slot] = m;
      }
      int64_t* o = out + ((b * N) + n0 + q) * k;
      const int64_t base = batch_global ? b * N : 0;
      for (int j = 0; j < k; ++j) o[j] = best_index[j] + base;
    }
  }
}

// The same search in one pass per grid row on the CPU: the window's distances stay in a small local array
// instead of a (N, window^3) tensor written and read back several times.
torch::Tensor RestrictedKnnCpu(const torch::Tensor& coords_in, int k, int window, bool batch_global) {
  const torch::Tensor coords = coords_in.contiguous();
  const int64_t B = coords.size(0), P = coords.size(2), R = coords.size(3), C = coords.size(4);
  torch::Tensor result = torch::empty({B, P * R * C, k}, coords.options().dtype(torch::kLong));
  const float* data = coords.data_ptr<float>();
  int64_t* out = result.data_ptr<int64_t>();
  at::parallel_for(0, B * P * R, 4, [&](int64_t begin, int64_t end) {
    KnnRows(data, P, R, C, k, window / 2, begin, end, batch_global, out);
  });
  return result;
}

}  // namespace

torch::Tensor RestrictedKnn(const torch::Tensor& coords, int k, int window, bool batch_global) {
  if (coords.is_cpu() && coords.scalar_type() == torch::kFloat32)
    return RestrictedKnnCpu(coords, k, window, batch_global);
  const int64_t B = coords.size(0), P = coords.size(2), R = coords.size(3), C = coords.size(4);
  const int radius = window / 2;
  // Candidates outside the grid sit at infinity, so they are never chosen (Check() ensures k fits a corner).
  const torch::Tensor padded = torch::constant_pad_nd(coords, {radius, radius, radius, radius, radius, radius},
                                                      std::numeric_limits<float>::infinity());
  // (B, 3, P, R, C, window, window, window) view of every point's window; distances laid out
  // (B, P, R, C, window^3) so that topk runs along contiguous memory.
  const torch::Tensor windows = padded.unfold(2, window, 1).unfold(3, window, 1).unfold(4, window, 1);
  torch::Tensor distances;
  for (int i = 0; i < 3; ++i) {
    const torch::Tensor difference =
        windows.select(1, i).reshape({B, P, R, C, window * window * window}) - coords.select(1, i).unsqueeze(4);
    distances = i == 0 ? difference.square() : distances.addcmul_(difference, difference);
  }
  const torch::Tensor offset =
      std::get<1>(distances.topk(k, 4, /*largest=*/false, /*sorted=*/true)).permute({0, 4, 1, 2, 3});  // (B,k,P,R,C)
  const auto long_options = offset.options();
  const torch::Tensor a = torch::div(offset, window * window, "floor");
  const torch::Tensor b = torch::div(offset, window, "floor").remainder(window);
  const torch::Tensor c = offset.remainder(window);
  const torch::Tensor p = torch::arange(P, long_options).view({1, 1, P, 1, 1}) + a - radius;
  const torch::Tensor r = torch::arange(R, long_options).view({1, 1, 1, R, 1}) + b - radius;
  const torch::Tensor q = torch::arange(C, long_options).view({1, 1, 1, 1, C}) + c - radius;
  const torch::Tensor linear = (p * R + r) * C + q;  // (B, k, P, R, C)
  torch::Tensor result = linear.view({B, k, P * R * C}).permute({0, 2, 1}).contiguous();
  if (batch_global) result += torch::arange(B, long_options).view({B, 1, 1}) * (P * R * C);
  return result;
}

namespace {

// mean_j relu(rows[index[n, j]] + centre[n]) for every point n, in one pass: rows (M, C), centre (M, C),
// index (M, k), each row-major with its own row stride (column blocks of wider buffers). LibTorch would need
// ~3k passes over (M, C) tensors for the same result, which is memory-bound; here the k neighbour rows of a
// point are mostly in cache.
template <typename T>
struct GatherReluMeanArguments {
  const T* rows;
  int64_t rows_stride;
  const T* centre;
  int64_t centre_stride;
  const int64_t* index;
  T* out;
  int64_t out_stride;
  int64_t C, k;
  // Optional: relu(also[n]) into also_out[n] (the centre half of an EdgeConv), in the same pass.
  const T* also = nullptr;
  int64_t also_stride = 0;
  T* also_out = nullptr;
  int64_t also_out_stride = 0;
};

// T is float or c10::BFloat16 (stored as bfloat16, summed in float).
template <typename T>
MVS_CPU_CLONES void GatherReluMeanRange(const GatherReluMeanArguments<T>& a, int64_t begin, int64_t end) {
  const int64_t C = a.C, k = a.k;
  const float inverse_k = 1.0f / static_cast<float>(k);
  std::vector<float> centre(C), sum(C);
  for (int64_t n = begin; n < end; ++n) {
    const T* b = a.centre + n * a.centre_stride;
    for (int64_t c = 0; c < C; ++c) centre[c] = static_cast<float>(b[c]), sum[c] = 0.0f;
    for (int64_t j = 0; j < k; ++j) {
      const T* r = a.rows + a.index[n * k + j] * a.rows_stride;
      for (int64_t c = 0; c < C; ++c) {
        const float v = static_cast<float>(r[c]) + centre[c];
        sum[c] += v > 0.0f ? v : 0.0f;
      }
    }
    T* o = a.out + n * a.out_stride;
    for (int64_t c = 0; c < C; ++c) o[c] = static_cast<T>(sum[c] * inverse_k);
    if (a.also != nullptr) {
      const T* x = a.also + n * a.also_stride;
      T* y = a.also_out + n * a.also_out_stride;
      for (int64_t c = 0; c < C; ++c) {
        const float v = static_cast<float>(x[c]);
        y[c] = static_cast<T>(v > 0.0f ? v : 0.0f);
      }
    }
  }
}

// 2-D tensors of one dtype (float or bfloat16) whose rows are contiguous (a column block of a row-major
// buffer is); `also`: relu(also) into also_out as well.
void GatherReluMeanInto(const torch::Tensor& rows, const torch::Tensor& centre, const torch::Tensor& index,
                        torch::Tensor& out, const torch::Tensor& also = {}, torch::Tensor* also_out = nullptr) {
  const auto run = [&](auto zero) {
    using T = decltype(zero);
    GatherReluMeanArguments<T> a{
        rows.data_ptr<T>(), rows.stride(0), centre.data_ptr<T>(), centre.stride(0), index.data_ptr<int64_t>(),
        out.data_ptr<T>(),  out.stride(0),  centre.size(1),       index.size(1)};
    if (also.defined()) {
      a.also = also.data_ptr<T>();
      a.also_stride = also.stride(0);
      a.also_out = also_out->data_ptr<T>();
      a.also_out_stride = also_out->stride(0);
    }
    at::parallel_for(0, centre.size(0), 2048, [&](int64_t begin, int64_t end) { GatherReluMeanRange(a, begin, end); });
  };
  if (centre.scalar_type() == torch::kBFloat16)
    run(c10::BFloat16());
  else
    run(0.0f);
}

torch::Tensor GatherReluMean(const torch::Tensor& rows, const torch::Tensor& centre, const torch::Tensor& index) {
  torch::Tensor out = torch::empty_like(centre);
  GatherReluMeanInto(rows, centre, index, out);
  return out;
}

// FusedVariance in the variance mode of PointFlow's fetching.
FusedVarianceOptions FusedOptions(const FlowSettings& settings) {
  FusedVarianceOptions options;
  options.visibility_aware = settings.visibility_aware;
  options.drop_worst_sources = settings.drop_worst_sources;
  return options;
}

}  // namespace

EdgeConvImpl::EdgeConvImpl(int in, int out, bool with_center, Normalization normalization)
    : out_(out), with_center_(with_center), normalization_(normalization) {
  theta_ = register_module("theta", torch::nn::Conv1d(torch::nn::Conv1dOptions(in, out, 1).bias(false)));
  phi_ = register_module("phi", torch::nn::Conv1d(torch::nn::Conv1dOptions(in, out, 1).bias(false)));
  {
    norm_ = MakeNorm(normalization, output_channels(), 2);
    register_module("bn", norm_.ptr());
  }
}

torch::Tensor EdgeConvImpl::forward(const torch::Tensor& x, const torch::Tensor& knn) {
  const int64_t B = x.size(0), N = x.size(2), k = knn.size(2);
  const torch::Tensor theta = theta_->forward(x), phi = phi_->forward(x);
  MacCounter::Add(2 * B * N * theta_->weight.numel());
  if (normalization_ == Normalization::kBatchNorm && !is_training()) {
    // Eval-mode batch norm is a per-channel affine map: fold it, and walk the k neighbours one at a time
    // so that the (C, N, k) edge tensor is never held. The centre half is constant over k, so its mean is
    // itself.
    torch::Tensor scale, shift;
    FoldBatchNorm(norm_, &scale, &shift);
    const int64_t offset = with_center_ ? out_ : 0;
    const torch::Tensor diff_scale = scale.narrow(0, offset, out_).view({1, out_, 1});
    const torch::Tensor diff_shift = shift.narrow(0, offset, out_).view({1, out_, 1});
    // Point-major layout (B N, C): gathering a neighbour copies one contiguous row.
    const torch::Tensor neighbour_term = (phi * diff_scale).permute({0, 2, 1}).reshape({B * N, out_});
    const torch::Tensor centre_term = (diff_shift - theta * diff_scale).permute({0, 2, 1}).reshape({B * N, out_});
    const torch::Tensor global = (knn + torch::arange(B, knn.options()).view({B, 1, 1}) * N).reshape({B * N, k});
    torch::Tensor sum;
    if (neighbour_term.is_cpu()) {
      sum = GatherReluMean(neighbour_term.contiguous(), centre_term.contiguous(), global.contiguous());
    } else {
      sum = torch::zeros_like(centre_term);
      for (int64_t j = 0; j < k; ++j) {
        torch::Tensor edge = neighbour_term.index_select(0, global.select(1, j));
        sum.add_(edge.add_(centre_term).relu_());
      }
      sum.div_(static_cast<double>(k));
    }
    const torch::Tensor mean = sum.view({B, N, out_}).permute({0, 2, 1});
    if (!with_center_) return mean;
    const torch::Tensor centre =
        torch::relu(theta * scale.narrow(0, 0, out_).view({1, out_, 1}) + shift.narrow(0, 0, out_).view({1, out_, 1}));
    return torch::cat({centre, mean}, 1);
  }
  const torch::Tensor index = knn.reshape({B, 1, N * k}).expand({B, out_, N * k});
  const torch::Tensor neighbours = phi.gather(2, index).view({B, out_, N, k});
  const torch::Tensor centre = theta.unsqueeze(3);
  torch::Tensor edge = neighbours - centre;
  if (with_center_) edge = torch::cat({centre.expand({B, out_, N, k}), edge}, 1);
  return torch::relu(norm_.forward(edge)).mean(3);
}

void EdgeConvImpl::ForwardPointMajor(const torch::Tensor& x, const torch::Tensor& knn, torch::Tensor out) {
  torch::Tensor scale, shift;
  if (!FoldBatchNorm(norm_, &scale, &shift)) throw std::logic_error("EdgeConv: point-major needs batch norm");
  const torch::Tensor theta = theta_->weight.squeeze(2), phi = phi_->weight.squeeze(2);  // (out, in)
  const int64_t offset = with_center_ ? out_ : 0;
  const torch::Tensor diff_scale = scale.narrow(0, offset, out_).unsqueeze(1);
  // Columns of one product: the neighbour term phi x_j, the centre term -theta x_i of the difference (its
  // norm shift as bias), and with the centre half relu(theta x_i), normed.
  std::vector<torch::Tensor> weights = {phi * diff_scale, -(theta * diff_scale)};
  std::vector<torch::Tensor> biases = {torch::zeros({out_}, scale.options()), shift.narrow(0, offset, out_)};
  if (with_center_) {
    weights.push_back(theta * scale.narrow(0, 0, out_).unsqueeze(1));
    biases.push_back(shift.narrow(0, 0, out_));
  }
  // In x's dtype: bfloat16 products run on the CPU's bfloat16 units through oneDNN.
  const torch::Tensor terms = torch::addmm(torch::cat(biases).to(x.scalar_type()), x,
                                           torch::cat(weights).to(x.scalar_type()).t());  // (M, 2 or 3 out)
  MacCounter::Add(2 * x.size(0) * theta_->weight.numel());
  torch::Tensor mean = out.narrow(1, offset, out_);
  torch::Tensor centre = with_center_ ? out.narrow(1, 0, out_) : torch::Tensor();
  GatherReluMeanInto(terms.narrow(1, 0, out_), terms.narrow(1, out_, out_), knn, mean,
                     with_center_ ? terms.narrow(1, 2 * out_, out_) : torch::Tensor(), &centre);
}

PointFlowImpl::PointFlowImpl(int feature_channels, int coordinate_tiling, Normalization n) {
  const int in = feature_channels + 3 * coordinate_tiling;
  edge1_ = register_module("edge_conv1", EdgeConv(in, 32, false, n));
  edge2_ = register_module("edge_conv2", EdgeConv(32, 32, true, n));
  edge3_ = register_module("edge_conv3", EdgeConv(64, 64, true, n));
  head_ = register_module(
      "head", torch::nn::Sequential(Conv1dBlock(32 + 64 + 128, 64, n), Conv1dBlock(64, 64, n), Conv1dBlock(64, 16, n)));
  score_ = register_module("score", torch::nn::Conv1d(torch::nn::Conv1dOptions(16, 1, 1).bias(true)));
}

void PointFlowImpl::TileFeatures(const FlowContext& context, const torch::Tensor& hypothesis_depths, int row_begin,
                                 int col_begin, const FlowSettings& settings, torch::Tensor* features,
                                 torch::Tensor* coords, bool point_major) const {
  const int64_t B = hypothesis_depths.size(0), P = hypothesis_depths.size(1);
  const int rows = hypothesis_depths.size(2), cols = hypothesis_depths.size(3);
  const CameraBatch& reference = context.cameras[0];
  const torch::Tensor rays = PixelRays(reference.K, settings.scale, row_begin, rows, col_begin, cols);
  const torch::Tensor points = (rays.unsqueeze(2) * hypothesis_depths.view({B, 1, P, rows * cols})).view({B, 3, -1});

  // Dynamic feature fetching: every level of every view's pyramid, sampled at its own resolution.
  const std::vector<double> level_scales = {0.5, 0.25, 0.125};
  FusedVarianceOptions fused = FusedOptions(settings);
  fused.point_major = point_major;
  fused.bfloat16_output = point_major && settings.bfloat16;
  int64_t variance_channels = 0;
  for (const torch::Tensor& map : context.pyramids[0]) variance_channels += map.size(1);
  fused.point_major_columns = variance_channels + 3 * settings.coordinate_tiling;
  torch::Tensor variance;
  if (point_major && !FusedVarianceApplies(points, fused))
    throw std::logic_error("PointFlow: point-major features need FusedVariance");
  if (settings.fused_kernels && FusedVarianceApplies(points, fused)) {
    variance = FusedVariance(points, context.cameras, context.pyramids, level_scales, fused);
  } else {
    std::vector<VarianceAccumulator> variances(
        3, VarianceAccumulator(settings.visibility_aware, settings.drop_worst_sources));
    for (size_t v = 0; v < context.cameras.size(); ++v) {
      torch::Tensor uv, z;
      ProjectPoints(points, RelativeTransform(reference, context.cameras[v]), context.cameras[v].K, &uv, &z);
      const torch::Tensor mask = VisibilityMask(uv, z, context.cameras[v].extent);
      for (int level = 0; level < 3; ++level)
        variances[level].Add(SampleMap(context.pyramids[v][level], uv, level_scales[level]), mask);
    }
    variance = torch::cat({variances[0].Variance(), variances[1].Variance(), variances[2].Variance()}, 1);
  }
  // Coordinates in the reference camera frame relative to the view's depth range: scale invariant.
  const torch::Tensor lo = context.depth_min.to(torch::kFloat32).view({B, 1, 1});
  const torch::Tensor hi = context.depth_max.to(torch::kFloat32).view({B, 1, 1});
  const torch::Tensor centre = torch::cat({torch::zeros_like(lo), torch::zeros_like(lo), (lo + hi) * 0.5}, 1);
  const torch::Tensor normalized = (points - centre) / ((hi - lo) * 0.5);
  *coords = normalized.view({B, 3, P, rows, cols});
  if (point_major) {
    // The coordinates fill the columns FusedVariance left after the variance.
    const int64_t channels = variance.size(2), tiled = 3 * settings.coordinate_tiling;
    variance.narrow(2, channels - tiled, tiled)
        .view({B, -1, settings.coordinate_tiling, 3})
        .copy_(normalized.permute({0, 2, 1}).unsqueeze(2));
    *features = variance.view({-1, channels});
    return;
  }
  *features = torch::cat({variance, normalized.repeat({1, settings.coordinate_tiling, 1})}, 1);
}

torch::Tensor PointFlowImpl::TileScores(const torch::Tensor& features, const torch::Tensor& coords,
                                        const FlowSettings& settings) {
  const torch::Tensor knn = RestrictedKnn(coords, settings.num_neighbors, settings.knn_window);
  const torch::Tensor e1 = edge1_->forward(features, knn);
  const torch::Tensor e2 = edge2_->forward(e1, knn);
  const torch::Tensor e3 = edge3_->forward(e2, knn);
  const torch::Tensor hidden = head_->forward(torch::cat({e1, e2, e3}, 1));
  const torch::Tensor score = score_->forward(hidden);
  MacCounter::Add(hidden.size(0) * hidden.size(2) * score_->weight.numel());
  const auto& s = coords.sizes();
  return score.view({s[0], s[2], s[3], s[4]});
}

bool PointFlowImpl::UsesPointMajorKernels(const torch::Tensor& depth, const FlowSettings& settings) const {
  if (!settings.fused_kernels || is_training()) return false;
  if (!edge1_->HasBatchNorm() || !edge2_->HasBatchNorm() || !edge3_->HasBatchNorm()) return false;
  return FusedVarianceApplies(depth, FusedOptions(settings));  // CPU, float32, no autograd
}

torch::Tensor PointFlowImpl::TileScoresPointMajor(torch::Tensor features, const torch::Tensor& coords,
                                                  const FlowSettings& settings) {
  const auto& s = coords.sizes();
  const int64_t B = s[0], N = s[2] * s[3] * s[4];
  const torch::Tensor global =
      RestrictedKnn(coords, settings.num_neighbors, settings.knn_window, /*batch_global=*/true).view({B * N, -1});
  // The three EdgeConvs write side by side into the head's input, so that no concatenation is needed.
  const int64_t c1 = edge1_->output_channels(), c2 = edge2_->output_channels(), c3 = edge3_->output_channels();
  torch::Tensor input = settings.bfloat16 ? features.to(torch::kBFloat16) : features;  // no copy when it is
  torch::Tensor edges = torch::empty({B * N, c1 + c2 + c3}, input.options());
  edge1_->ForwardPointMajor(input, global, edges.narrow(1, 0, c1));
  features = input = torch::Tensor();  // the largest tensor of the tile: freed before the next layers allocate
  edge2_->ForwardPointMajor(edges.narrow(1, 0, c1), global, edges.narrow(1, c1, c2));
  edge3_->ForwardPointMajor(edges.narrow(1, c1, c2), global, edges.narrow(1, c1 + c2, c3));
  torch::Tensor hidden = edges;
  for (const auto& child : head_->children()) {
    auto block = std::dynamic_pointer_cast<Conv1dBlockImpl>(child);
    hidden = block->ForwardPointMajor(hidden);
  }
  edges = torch::Tensor();
  const torch::Tensor score = torch::addmm(score_->bias.to(hidden.scalar_type()), hidden,
                                           score_->weight.squeeze(2).to(hidden.scalar_type()).t())
                                  .to(torch::kFloat32);  // (B N, 1)
  MacCounter::Add(hidden.size(0) * score_->weight.numel());
  return score.view({B, s[2], s[3], s[4]});
}

FlowResult PointFlowImpl::forward(const FlowContext& context, const torch::Tensor& depth, const torch::Tensor& interval,
                                  const FlowSettings& settings) {
  const int64_t B = depth.size(0), h = depth.size(2), w = depth.size(3);
  const int m = settings.hypotheses_half, P = 2 * m + 1;
  const int halo = 3 * (settings.knn_window / 2);  // three EdgeConvs, each reaching one window radius
  const torch::Tensor step = interval * settings.step_fraction;
  const torch::Tensor k_values = torch::arange(-m, m + 1, depth.options()).view({1, P, 1, 1});

  // Tile size: whole rows when they fit the point budget, else squares; small squares when only a region
  // of interest is refined, so that tiles without it can be skipped.
  int64_t tile_w = w, tile_h = settings.chunk_points / (P * w) - 2 * halo;
  if (tile_h < 8 || settings.roi.defined()) {
    int64_t side = static_cast<int64_t>(std::sqrt(static_cast<double>(settings.chunk_points) / P)) - 2 * halo;
    side = std::max<int64_t>(side, 8);
    if (settings.roi.defined()) side = std::min<int64_t>(side, settings.roi_tile_size);
    tile_w = std::min(w, side);
    tile_h = side;
  }
  tile_h = std::max<int64_t>(1, std::min(h, tile_h));

  const bool point_major = UsesPointMajorKernels(depth, settings);
  FlowResult result;
  result.step = step;
  result.points_full = B * P * h * w;
  std::vector<torch::Tensor> depth_rows, confidence_rows;
  for (int64_t r0 = 0; r0 < h; r0 += tile_h) {
    const int64_t r1 = std::min(h, r0 + tile_h);
    std::vector<torch::Tensor> depth_tiles, confidence_tiles;
    for (int64_t c0 = 0; c0 < w; c0 += tile_w) {
      const int64_t c1 = std::min(w, c0 + tile_w);
      const torch::Tensor inner_depth = depth.index({Slice(), Slice(), Slice(r0, r1), Slice(c0, c1)});
      torch::Tensor inner_roi;
      if (settings.roi.defined()) {
        inner_roi = settings.roi.index({Slice(), Slice(), Slice(r0, r1), Slice(c0, c1)});
        if (!inner_roi.any().item<bool>()) {
          depth_tiles.push_back(inner_depth);
          confidence_tiles.push_back(torch::zeros_like(inner_depth));
          continue;
        }
        result.points_refined += P * inner_roi.sum().item<int64_t>();
      } else {
        result.points_refined += B * P * (r1 - r0) * (c1 - c0);
      }
      const int64_t R0 = std::max<int64_t>(0, r0 - halo), R1 = std::min(h, r1 + halo);
      const int64_t C0 = std::max<int64_t>(0, c0 - halo), C1 = std::min(w, c1 + halo);
      const auto outer = std::vector<torch::indexing::TensorIndex>{Slice(), Slice(), Slice(R0, R1), Slice(C0, C1)};
      const torch::Tensor hypotheses = depth.index(outer) + k_values * step.index(outer);  // (B, P, rows, cols)
      result.points_processed += hypotheses.numel();
      torch::Tensor features, coords;
      TileFeatures(context, hypotheses, R0, C0, settings, &features, &coords, point_major);
      const torch::Tensor scores = (point_major ? TileScoresPointMajor(std::move(features), coords, settings)
                                                : TileScores(features, coords, settings))
                                       .index({Slice(), Slice(), Slice(r0 - R0, r1 - R0), Slice(c0 - C0, c1 - C0)});
      const torch::Tensor probability = torch::softmax(-scores, 1);
      const torch::Tensor expected = (probability * k_values).sum(1, true);  // in steps, in [-m, m]
      torch::Tensor refined = inner_depth + expected * step.index({Slice(), Slice(), Slice(r0, r1), Slice(c0, c1)});
      const torch::Tensor lower = (expected + m).floor().clamp(0, P - 2).to(torch::kLong);
      torch::Tensor confidence = probability.gather(1, lower) + probability.gather(1, lower + 1);
      if (inner_roi.defined()) {
        refined = torch::where(inner_roi, refined, inner_depth);
        confidence = torch::where(inner_roi, confidence, torch::zeros_like(confidence));
      }
      depth_tiles.push_back(refined);
      confidence_tiles.push_back(confidence);
    }
    depth_rows.push_back(torch::cat(depth_tiles, 3));
    confidence_rows.push_back(torch::cat(confidence_tiles, 3));
  }
  result.depth = torch::cat(depth_rows, 2);
  result.confidence = torch::cat(confidence_rows, 2);
  return result;
}

}  // namespace mvs
