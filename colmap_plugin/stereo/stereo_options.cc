// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/stereo_options.h"

#include "colmap_plugin/formats/option_values.h"
#include "pointmvsnet/methods/depth_method.h"

#include <algorithm>

#include <cmath>
#include <stdexcept>
#include <string>

namespace mvs {

void ParseShard(const std::string& text, int* index, int* count) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    size_t used_index = 0, used_count = 0;
    *index = std::stoi(text.substr(0, slash), &used_index);
    *count = std::stoi(text.substr(slash + 1), &used_count);
    if (used_index != slash || used_count != text.size() - slash - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard: expected 'i/n' (e.g. 0/4), got '" + text + "'");
  }
  if (*count < 1 || *index < 0 || *index >= *count) {
    throw std::invalid_argument("--shard: need 0 <= i < n, got '" + text + "'");
  }
}

void StereoOptions::Check() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(!workspace_path.empty(), "--workspace_path is required");
  if (!IsDepthMethod(method)) {
    std::string known;
    for (const std::string& name : DepthMethodNames()) known += (known.empty() ? "" : " or ") + name;
    require(false, "--PatchMatchStereo.method must be " + known + ", got '" + method + "'");
  }
  PlaneSweep().Check();
  for (const double share : extra_sweep_window_shares) {
    require(share > 0 && share < 0.5,
            "--PatchMatchStereo.sweep_candidate_extra_window_shares: each share must be "
            "in (0, 0.5), got " +
                std::to_string(share));
  }
  require(PlaneSweep().extra_window_shares.empty() || DepthMethodTraitsOf(method).sweeps_planes,
          "--PlaneSweep.extra_window_shares needs --PatchMatchStereo.method plane_sweep (the network's further sweeps "
          "are --PatchMatchStereo.sweep_candidate_extra_window_shares)");
  require(workspace_format == "COLMAP", "--workspace_format: only COLMAP is supported, got '" + workspace_format + "'");
  CheckImageSizeLimit(max_image_size, "patch_match_stereo", "--PatchMatchStereo.max_image_size");
  CheckImageSizeLimit(coarse_max_image_size, "patch_match_stereo", "--PointMVSNet.coarse_max_image_size");
  network_working.Check("--PointMVSNet.");
  require(num_source_views >= 1, "--PointMVSNet.num_source_views must be >= 1");
  require(adapt_max_views >= 1, "--PointMVSNet.adapt_max_views must be >= 1");
  require(adapt_chunk_points == 0 || adapt_chunk_points >= 1000,
          "--PointMVSNet.adapt_chunk_points must be 0 or >= 1000");
  for (const std::string& module : adapt_modules) {
    require(module == "coarse_feature" || module == "flow_feature" || module == "volume_unet" || module == "point_flow",
            "--PointMVSNet.adapt_modules: unknown part '" + module +
                "' (coarse_feature, flow_feature, volume_unet or point_flow)");
  }
  require(num_depth_planes >= 8 && num_depth_planes % 8 == 0, "--PointMVSNet.num_depth_planes must be a multiple of 8");
  require(sweep_candidate_num_planes == -1 || sweep_candidate_num_planes >= 2,
          "--PatchMatchStereo.sweep_candidate_num_planes must be -1 or >= 2");
  CheckDropWorstSources(drop_worst_sources, "patch_match_stereo", "--PointMVSNet.drop_worst_sources");
  require(num_iterations >= 0 && num_iterations <= 4, "--PointMVSNet.num_iterations must be 0..4");
  if (!flow_step_fractions.empty()) {
    const std::vector<double> steps = FlowStepFractions();
    require(steps.size() == static_cast<size_t>(num_iterations),
            "--PointMVSNet.flow_step_fractions " + flow_step_fractions + ": " + std::to_string(steps.size()) +
                " steps for --PointMVSNet.num_iterations " + std::to_string(num_iterations));
    for (double step : steps) require(step > 0, "--PointMVSNet.flow_step_fractions must be positive");
  }
  require(device == "auto" || device == "cpu" || device == "cuda", "--PointMVSNet.device must be auto, cpu or cuda");
  require(num_threads == -1 || num_threads >= 1, "--PointMVSNet.num_threads must be -1 or >= 1");
  require(bfloat16 >= -1 && bfloat16 <= 1, "--PointMVSNet.bfloat16 must be -1 (auto), 0 or 1");
  CudaDeviceIndex();  // throws on a malformed gpu_index
  require(first_view >= 0, "--first_view must be >= 0");
  require(last_view == -1 || last_view >= first_view, "--last_view must be -1 or >= --first_view");
  require(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count, "--shard: need 0 <= i < n");
  depth_range.Check();
  refinement.Check("--PhotometricRefinement.");
  PhotometricFilterOptions photometric;
  photometric.min_confidence = min_confidence;
  photometric.Check();
  geometric.Check();
}

StereoViewPlanOptions StereoOptions::ViewPlanOptions() const {
  StereoViewPlanOptions plan;
  plan.max_sources = num_source_views;
  plan.depth_range = depth_range;
  plan.allow_missing_files = allow_missing_files;
  return plan;
}

int StereoOptions::CudaDeviceIndex() const {
  // COLMAP takes "0,1,2" for several GPUs; one process here uses one device, the first.
  const std::string first = gpu_index.substr(0, gpu_index.find(','));
  try {
    size_t used = 0;
    const int index = std::stoi(first, &used);
    if (used == first.size() && index >= -1) return std::max(index, 0);
  } catch (const std::exception&) {
  }
  throw std::invalid_argument("--PatchMatchStereo.gpu_index must be -1 or a device index (e.g. 0 or 0,1), got '" +
                              gpu_index + "'");
}

size_t StereoOptions::NumSweepMapKinds() const {
  if (DepthMethodTraitsOf(method).sweeps_planes)
    return PlaneSweep().extra_window_shares.empty() ? 0 : 1 + PlaneSweep().extra_window_shares.size();
  return sweep_candidate ? 1 + extra_sweep_window_shares.size() : 0;
}

std::vector<double> StereoOptions::FlowStepFractions() const {
  return ParseNumberList(flow_step_fractions, "patch_match_stereo", "--PointMVSNet.flow_step_fractions");
}

}  // namespace mvs
