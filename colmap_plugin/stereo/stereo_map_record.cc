// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/stereo_map_record.h"

#include "colmap_plugin/formats/option_values.h"
#include "pointmvsnet/methods/depth_method.h"
#include "pointmvsnet/methods/method_options_section.h"

namespace mvs {
namespace {

std::string Join(const std::vector<std::string>& items) {
  std::string joined;
  for (size_t i = 0; i < items.size(); ++i) joined += (i ? "," : "") + items[i];
  return joined;
}

std::string JoinNumbers(const std::vector<double>& items) {
  std::vector<std::string> text;
  for (const double item : items) text.push_back(FormatDouble(item));
  return Join(text);
}

void AddPlaneSweep(const PlaneSweepOptions& sweep, int num_planes, MapRecord* record) {
  const std::string p = "plane_sweep.";
  record->Set(p + "num_planes", std::to_string(num_planes));
  record->Set(p + "inverse_depth", std::to_string(sweep.inverse_depth));
  record->Set(p + "window_radius", std::to_string(sweep.window_radius));
  record->Set(p + "window_share", FormatDouble(sweep.window_share));
  record->Set(p + "min_texture_sigma", FormatDouble(sweep.min_texture_sigma));
  record->Set(p + "min_ncc", FormatDouble(sweep.min_ncc));
  record->Set(p + "confidence_temperature", FormatDouble(sweep.confidence_temperature));
  record->Set(p + "semi_global", std::to_string(sweep.semi_global));
  if (sweep.semi_global) {
    const SemiGlobalOptions& s = sweep.semi_global_options;
    record->Set(p + "semi_global_options", std::to_string(s.num_paths) + "," + FormatDouble(s.small_penalty) + "," +
                                               FormatDouble(s.large_penalty) + "," + FormatDouble(s.edge_gray_levels));
  }
}

void AddRefinement(const PhotometricRefinementOptions& r, MapRecord* record) {
  const std::string p = "refinement.";
  record->Set(p + "rounds", std::to_string(r.rounds));
  if (!r.Enabled()) return;
  record->Set(p + "search", FormatDouble(r.search_range) + "," + std::to_string(r.steps_per_side) + "," +
                                std::to_string(r.refine_steps_per_side));
  record->Set(p + "window_radius", std::to_string(r.window_radius));
  record->Set(p + "min_ncc", FormatDouble(r.min_ncc));
  record->Set(p + "min_peak_margin", FormatDouble(r.min_peak_margin));
  record->Set(p + "min_gain", FormatDouble(r.min_gain) + "," + FormatDouble(r.gain_free_range));
  record->Set(p + "min_texture_sigma", FormatDouble(r.min_texture_sigma));
  record->Set(p + "num_best_sources", std::to_string(r.num_best_sources));
  record->Set(p + "shape", std::to_string(r.shape_median_size) + "," + FormatDouble(r.first_shape_sigma));
  record->Set(p + "drop_unconfirmed", std::to_string(r.drop_unconfirmed));
}

}  // namespace

MapRecord StereoMapRecord(const StereoOptions& o, const std::string& weights_sha256, const StereoViewSettings& view) {
  MapRecord record;
  record.Set("made_by", kStereoRecordMaker);
  record.Set("method", o.method);
  for (const auto& [key, value] : MethodOptionValues(o.method, o.method_options)) record.Set(key, value);
  record.Set("image_size", std::to_string(view.width) + "x" + std::to_string(view.height));
  record.Set("max_image_size", std::to_string(o.max_image_size));
  const auto set_working_size = [&](const std::string& key, int width, int height) {
    if (width > 0 && width < view.width) record.Set(key, std::to_string(width) + "x" + std::to_string(height));
  };
  record.Set("sources", Join(view.sources));
  record.Set("depth_range", FormatDouble(view.depth_min) + "," + FormatDouble(view.depth_max));
  record.Set("photometric_filter", o.filter ? "1 min_confidence " + JoinNumbers(o.min_confidence) : "0");
  const NormalMapOptions& normals = o.geometric.normals;
  record.Set("normals", std::to_string(normals.window_radius) + "," + std::to_string(normals.window_step) + "," +
                            FormatDouble(normals.max_relative_depth_difference));
  const DepthMethodTraits traits = DepthMethodTraitsOf(o.method);
  if (!traits.learned) {  // a classical method: its sweep's settings if it is the sweep, no network
    if (traits.sweeps_planes) {
      AddPlaneSweep(o.PlaneSweep().sweep, o.SweepNumPlanes(), &record);
      set_working_size("plane_sweep.working_size", view.sweep_width, view.sweep_height);
      record.Set("plane_sweep.extra_window_shares", JoinNumbers(o.PlaneSweep().extra_window_shares));
    }
    return record;
  }
  record.Set("weights_sha256", weights_sha256);
  set_working_size("network_working_size", view.network_width, view.network_height);
  record.Set("network", "planes " + std::to_string(o.num_depth_planes) + ", iterations " +
                            std::to_string(o.num_iterations) + ", steps " +
                            (o.flow_step_fractions.empty() ? "default" : o.flow_step_fractions) + ", coarse max " +
                            std::to_string(o.coarse_max_image_size) + ", drop_worst_sources " +
                            std::to_string(o.drop_worst_sources));
  record.Set("inference", "fused_kernels " + std::to_string(o.fused_kernels) + ", bfloat16 " +
                              std::to_string(o.bfloat16) + ", foveated " + std::to_string(o.foveated) +
                              ", upsample_maps " + std::to_string(o.upsample_maps));
  record.Set("adapt_statistics", o.adapt_statistics ? "1 views " + std::to_string(o.adapt_max_views) + ", crop " +
                                                          FormatDouble(o.adapt_crop_share) + ", chunk " +
                                                          std::to_string(o.adapt_chunk_points) + ", modules " +
                                                          (o.adapt_modules.empty() ? "all" : Join(o.adapt_modules))
                                                    : "0");
  AddRefinement(o.refinement, &record);
  record.Set("keep_unrefined", std::to_string(o.keep_unrefined && o.refinement.Enabled()));
  record.Set("sweep_candidate", std::to_string(o.sweep_candidate));
  if (o.sweep_candidate) {
    AddPlaneSweep(o.PlaneSweep().sweep, o.CandidateSweepNumPlanes(), &record);
    set_working_size("plane_sweep.working_size", view.sweep_width, view.sweep_height);
    record.Set("plane_sweep.extra_window_shares", JoinNumbers(o.extra_sweep_window_shares));
  }
  return record;
}

MapRecord ImportedMapRecord(const std::string& input_path, int width, int height) {
  MapRecord record;
  record.Set("made_by", kImportRecordMaker);
  record.Set("input_path", input_path);
  record.Set("image_size", std::to_string(width) + "x" + std::to_string(height));
  return record;
}

}  // namespace mvs
