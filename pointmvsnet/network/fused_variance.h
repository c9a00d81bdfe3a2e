// SPDX-License-Identifier: BSD-3-Clause
// Feature fetching and the variance over views in one pass per point, for inference on the CPU.
//
// The tensor form (ProjectPoints, VisibilityMask, SampleMap and VarianceAccumulator, view_geometry.h) makes
// about a dozen passes over (B, C, N) tensors per view and level; PointFlow's fetching was 70 % of its time.
// Here each point is projected into every view once, its bilinear samples are read from channels-last maps
// (four contiguous rows per sample) and the variance is accumulated in registers: the same values, to
// rounding, as VarianceAccumulator in its inference modes.
#pragma once

#include "pointmvsnet/network/view_geometry.h"

#include <torch/torch.h>

#include <vector>

namespace mvs {

struct FusedVarianceOptions {
  bool visibility_aware = true;
  int drop_worst_sources = 0;  // 0 or 1 (VarianceAccumulator's streaming mode); ignored without visibility
  // The cost volume's form: view 0 is not projected, point n takes the reference map's pixel n mod (h w)
  // (the points lie on that pixel's ray), always visible. Needs a single level.
  bool reference_on_grid = false;
  bool point_major = false;  // return (B, N, sum C_level) instead of (B, sum C_level, N)
  // Point-major only: rows this wide (>= sum C_level), the variance in the first columns and the rest left for
  // the caller to fill (PointFlow's coordinates), so that no concatenation copies the features. 0: sum C_level.
  int64_t point_major_columns = 0;
  bool bfloat16_output = false;  // the result in bfloat16 (computed in float), for bfloat16 products downstream
};

// Whether FusedVariance computes what VarianceAccumulator would for these inputs: CPU, float32, no
// autograd, and a variance mode it implements.
bool FusedVarianceApplies(const torch::Tensor& points, const FusedVarianceOptions& options);

// points (B, 3, N) float32 in the reference camera frame; maps[view][level] (B, C_level, h, w) at
// map_scales[level] of the network input; cameras[0] is the reference. Returns (B, sum C_level, N) (or
// point-major, as options say): per level
// the variance over views of the bilinear samples (zero outside a map), visibility-weighted as options say.
torch::Tensor FusedVariance(const torch::Tensor& points, const std::vector<CameraBatch>& cameras,
                            const std::vector<std::vector<torch::Tensor>>& maps, const std::vector<double>& map_scales,
                            const FusedVarianceOptions& options);

}  // namespace mvs
