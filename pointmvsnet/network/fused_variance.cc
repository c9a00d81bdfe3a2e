// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/network/fused_variance.h"

#include "pointmvsnet/network/cpu_clones.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mvs {
namespace {

// One view of one batch element, in float32 as the tensor path computes it.
struct ViewProjection {
  float R[9], t[3], K[9];
  float max_u, max_v;  // extent - 1
};

struct LevelMap {
  const float* data;               // (B, h, w, C) channels-last
  int64_t h, w, channels, offset;  // offset: first output channel of this level
  float to_grid_x, to_grid_y;      // image coordinate -> grid_sample's [-1, 1]
};

// grid_sample(bilinear, zeros, align_corners = true) at normalised (gx, gy), with its weights and tap order.
inline void SampleBilinear(const float* map, const LevelMap& level, float gx, float gy, float* out) {
  const int64_t C = level.channels;
  std::fill(out, out + C, 0.0f);
  const float ix = ((gx + 1.0f) / 2.0f) * static_cast<float>(level.w - 1);
  const float iy = ((gy + 1.0f) / 2.0f) * static_cast<float>(level.h - 1);
  if (!std::isfinite(ix) || !std::isfinite(iy)) return;
  const float fx = std::floor(ix), fy = std::floor(iy);
  const int64_t x0 = static_cast<int64_t>(fx), y0 = static_cast<int64_t>(fy);
  const float east = ix - fx, west = (fx + 1.0f) - ix, south = iy - fy, north = (fy + 1.0f) - iy;
  const float weights[4] = {west * north, east * north, west * south, east * south};
  const int64_t xs[4] = {x0, x0 + 1, x0, x0 + 1}, ys[4] = {y0, y0, y0 + 1, y0 + 1};
  for (int tap = 0; tap < 4; ++tap) {
    if (xs[tap] < 0 || xs[tap] >= level.w || ys[tap] < 0 || ys[tap] >= level.h) continue;
    const float* row = map + (ys[tap] * level.w + xs[tap]) * C;
    const float weight = weights[tap];
    for (int64_t c = 0; c < C; ++c) out[c] += row[c] * weight;
  }
}

ViewProjection MakeProjection(const RelativePose& pose, const CameraBatch& camera, int64_t b) {
  ViewProjection view;
  const torch::Tensor R = pose.R[b].contiguous(), t = pose.t[b].reshape({3}).contiguous();
  const torch::Tensor K = camera.K[b].to(torch::kFloat32).contiguous();
  const torch::Tensor extent = camera.extent[b].to(torch::kFloat32).contiguous();
  std::copy_n(R.data_ptr<float>(), 9, view.R);
  std::copy_n(t.data_ptr<float>(), 3, view.t);
  std::copy_n(K.data_ptr<float>(), 9, view.K);
  view.max_u = extent.data_ptr<float>()[0] - 1.0f;
  view.max_v = extent.data_ptr<float>()[1] - 1.0f;
  return view;
}

// Image coordinates (u, v) and visibility of reference-frame point p in a view (ProjectPoints, VisibilityMask).
inline float Project(const ViewProjection& view, const float p[3], float* u, float* v) {
  float camera[3], homogeneous[3];
  for (int i = 0; i < 3; ++i)
    camera[i] = view.R[3 * i] * p[0] + view.R[3 * i + 1] * p[1] + view.R[3 * i + 2] * p[2] + view.t[i];
  for (int i = 0; i < 3; ++i)
    homogeneous[i] = view.K[3 * i] * camera[0] + view.K[3 * i + 1] * camera[1] + view.K[3 * i + 2] * camera[2];
  const float z = homogeneous[2];
  const float safe_z = z > 1e-12f ? z : 1e-12f;
  *u = homogeneous[0] / safe_z;
  *v = homogeneous[1] / safe_z;
  const bool inside = *u >= 0.0f && *u <= view.max_u && *v >= 0.0f && *v <= view.max_v && z > 0.0f;
  return inside ? 1.0f : 0.0f;
}

// What one pass over points [begin, end) needs.
struct FusedKernel {
  const float* points;
  void* out;  // float, or c10::BFloat16 where `bfloat16`
  bool bfloat16;
  int64_t B, N, V, L, C_all, batch_stride, point_stride, channel_stride;
  bool streaming, visibility_aware, reference_on_grid;
  const ViewProjection* projections;  // [view * B + b]
  const LevelMap* levels;             // [view * L + level]
};

template <typename T>
MVS_CPU_CLONES void FusedVarianceRange(const FusedKernel& kernel, int64_t begin, int64_t end) {
  const int64_t B = kernel.B, N = kernel.N, V = kernel.V, L = kernel.L, C_all = kernel.C_all;
  const int64_t batch_stride = kernel.batch_stride, point_stride = kernel.point_stride;
  const int64_t channel_stride = kernel.channel_stride;
  const bool streaming = kernel.streaming;
  const float* point_data = kernel.points;
  T* out = static_cast<T*>(kernel.out);
  const ViewProjection* projections = kernel.projections;
  const LevelMap* levels = kernel.levels;
  std::vector<float> sample(C_all), reference(C_all), sum(C_all), sum_squares(C_all), worst(C_all);
  std::vector<float> count(L), worst_visible(L), worst_score(L);
  for (int64_t flat = begin; flat < end; ++flat) {
    const int64_t b = flat / N, n = flat % N;
    const float p[3] = {point_data[(b * 3) * N + n], point_data[(b * 3 + 1) * N + n], point_data[(b * 3 + 2) * N + n]};
    float num_visible = 0.0f;
    for (int64_t v = 0; v < V; ++v) {
      float visible = 1.0f, u = 0.0f, w = 0.0f;
      const bool on_grid = v == 0 && kernel.reference_on_grid;
      if (!on_grid) visible = Project(projections[v * B + b], p, &u, &w);
      for (int64_t level = 0; level < L; ++level) {
        const LevelMap& m = levels[v * L + level];
        const int64_t C = m.channels, o = m.offset;
        float* f = sample.data() + o;
        const float* map = m.data + b * m.h * m.w * C;
        if (on_grid) {
          std::copy_n(map + (n % (m.h * m.w)) * C, C, f);
        } else if (v > 0 && visible == 0.0f && kernel.visibility_aware) {
          std::fill(f, f + C, 0.0f);  // a source's invisible sample has weight 0 in every visibility-aware mode
        } else {
          const float gx = std::clamp(u * m.to_grid_x - 1.0f, -4.0f, 4.0f);
          const float gy = std::clamp(w * m.to_grid_y - 1.0f, -4.0f, 4.0f);
          SampleBilinear(map, m, gx, gy, f);
        }
        float* s = sum.data() + o;
        float* q = sum_squares.data() + o;
        if (!streaming) {
          const float weight = kernel.visibility_aware ? visible : 1.0f;
          if (v == 0) {
            for (int64_t c = 0; c < C; ++c) s[c] = f[c] * weight, q[c] = f[c] * f[c] * weight;
            count[level] = weight;
          } else {
            for (int64_t c = 0; c < C; ++c) s[c] += f[c] * weight, q[c] += f[c] * f[c] * weight;
            count[level] += weight;
          }
          continue;
        }
        // VarianceAccumulator::AddStreaming, per sample.
        float* r = reference.data() + o;
        float* x = worst.data() + o;
        if (v == 0) {
          for (int64_t c = 0; c < C; ++c) r[c] = f[c], s[c] = f[c] * visible, q[c] = f[c] * f[c] * visible;
          count[level] = visible;
          continue;
        }
        float score = 0.0f;
        for (int64_t c = 0; c < C; ++c) score += (f[c] - r[c]) * (f[c] - r[c]);
        score = visible > 0.0f ? score / static_cast<float>(C) : -1.0f;
        if (v == 1) {
          std::copy_n(f, C, x);
          worst_visible[level] = visible;
          worst_score[level] = score;
          continue;
        }
        const bool replace = score > worst_score[level];
        const float* kept = replace ? x : f;
        const float kept_visible = replace ? worst_visible[level] : visible;
        for (int64_t c = 0; c < C; ++c) s[c] += kept[c] * kept_visible, q[c] += kept[c] * kept[c] * kept_visible;
        count[level] += kept_visible;
        if (replace) {
          std::copy_n(f, C, x);
          worst_visible[level] = visible;
          worst_score[level] = score;
        }
      }
      if (v > 0) num_visible += visible;
    }
    for (int64_t level = 0; level < L; ++level) {
      const LevelMap& m = levels[level];
      const int64_t C = m.channels, o = m.offset;
      float* s = sum.data() + o;
      float* q = sum_squares.data() + o;
      float total = count[level];
      if (streaming && V >= 2) {
        // The worst source counts where it may not be left out (StreamingVariance).
        const float keep = V <= 3 ? worst_visible[level] : (num_visible <= 2.5f ? worst_visible[level] : 0.0f);
        const float* x = worst.data() + o;
        for (int64_t c = 0; c < C; ++c) s[c] += x[c] * keep, q[c] += x[c] * x[c] * keep;
        total += keep;
      }
      total = std::max(total, 1.0f);
      T* destination = out + b * batch_stride + n * point_stride + o * channel_stride;
      for (int64_t c = 0; c < C; ++c) {
        const float mean = s[c] / total;
        destination[c * channel_stride] = static_cast<T>(std::max(q[c] / total - mean * mean, 0.0f));
      }
    }
  }
}

}  // namespace

// As VarianceAccumulator: sources are left out only in the visibility-aware variance.
int SourcesLeftOut(const FusedVarianceOptions& options) {
  return options.visibility_aware ? options.drop_worst_sources : 0;
}

bool FusedVarianceApplies(const torch::Tensor& points, const FusedVarianceOptions& options) {
  if (torch::GradMode::is_enabled() || !points.is_cpu() || points.scalar_type() != torch::kFloat32) return false;
  return SourcesLeftOut(options) <= 1;
}

torch::Tensor FusedVariance(const torch::Tensor& points_in, const std::vector<CameraBatch>& cameras,
                            const std::vector<std::vector<torch::Tensor>>& maps, const std::vector<double>& map_scales,
                            const FusedVarianceOptions& options) {
  if (!FusedVarianceApplies(points_in, options))
    throw std::invalid_argument("FusedVariance: needs CPU float32 points, no autograd, and drop_worst_sources 0 or 1");
  const int64_t V = static_cast<int64_t>(cameras.size()), L = static_cast<int64_t>(map_scales.size());
  if (V < 1 || static_cast<int64_t>(maps.size()) != V || (options.reference_on_grid && L != 1))
    throw std::invalid_argument("FusedVariance: one map list per camera; a reference on the grid needs one level");
  const torch::Tensor points = points_in.contiguous();
  const int64_t B = points.size(0), N = points.size(2);

  std::vector<torch::Tensor> channels_last;  // [view * L + level], kept alive while the kernel reads them
  std::vector<LevelMap> levels(V * L);
  int64_t total_channels = 0;
  for (int64_t level = 0; level < L; ++level) {
    const int64_t C = maps[0][level].size(1);
    for (int64_t v = 0; v < V; ++v) {
      const torch::Tensor& map = maps[v][level];
      channels_last.push_back(map.to(torch::kFloat32).permute({0, 2, 3, 1}).contiguous());
      LevelMap& m = levels[v * L + level];
      m.data = channels_last.back().data_ptr<float>();
      m.h = map.size(2);
      m.w = map.size(3);
      m.channels = C;
      m.offset = total_channels;
      // As SampleMap computes it: the scalar is applied in float.
      m.to_grid_x = static_cast<float>(map_scales[level] * 2.0 / std::max<int64_t>(m.w - 1, 1));
      m.to_grid_y = static_cast<float>(map_scales[level] * 2.0 / std::max<int64_t>(m.h - 1, 1));
    }
    total_channels += C;
  }
  std::vector<ViewProjection> projections(V * B);
  for (int64_t v = 0; v < V; ++v) {
    const RelativePose pose = RelativeTransform(cameras[0], cameras[v]);
    for (int64_t b = 0; b < B; ++b) projections[v * B + b] = MakeProjection(pose, cameras[v], b);
  }

  const int64_t columns = std::max(options.point_major_columns, total_channels);
  const auto result_options = points.options().dtype(options.bfloat16_output ? torch::kBFloat16 : torch::kFloat32);
  torch::Tensor result = options.point_major ? torch::empty({B, N, columns}, result_options)
                                             : torch::empty({B, total_channels, N}, result_options);
  // Where channel c of point n of batch element b goes: b * batch_stride + n * point_stride + c * channel_stride.
  const int64_t batch_stride = options.point_major ? N * columns : total_channels * N;
  const int64_t point_stride = options.point_major ? columns : 1;
  const int64_t channel_stride = options.point_major ? 1 : N;
  const float* point_data = points.data_ptr<float>();
  void* out = result.data_ptr();
  const bool streaming = SourcesLeftOut(options) == 1;
  const int64_t C_all = total_channels;
  FusedKernel kernel{point_data,
                     out,
                     options.bfloat16_output,
                     B,
                     N,
                     V,
                     L,
                     C_all,
                     batch_stride,
                     point_stride,
                     channel_stride,
                     streaming,
                     options.visibility_aware,
                     options.reference_on_grid,
                     projections.data(),
                     levels.data()};
  at::parallel_for(0, B * N, 256, [&](int64_t begin, int64_t end) {
    if (kernel.bfloat16)
      FusedVarianceRange<c10::BFloat16>(kernel, begin, end);
    else
      FusedVarianceRange<float>(kernel, begin, end);
  });
  return result;
}

}  // namespace mvs
