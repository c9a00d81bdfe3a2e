// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/commands/stereo_runner.h"

#include "pointmvsnet/methods/plane_sweep_method.h"

#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/shipped_files.h"
#include "colmap_plugin/commands/stereo_map_record.h"
#include "colmap_plugin/commands/stereo_memory.h"
#include "colmap_plugin/commands/version.h"
#include "colmap_plugin/formats/file_lock.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/workspace.h"
#include "fusion_bridge/colmap_fusion.h"
#include "fusion_bridge/depth_sampling.h"
#include "fusion_bridge/map_camera.h"
#include "fusion_bridge/normals.h"
#include "fusion_bridge/photometric_filter.h"
#include "pointmvsnet/methods/depth_method.h"
#include "pointmvsnet/training/statistics_adaptation.h"
#include "view_selection/stereo_view_plan.h"
#include "view_selection/view_score.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <new>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace mvs {
namespace {

namespace fs = std::filesystem;

// The network's depth before the photometric refinement: stereo/depth_maps/<name>.unrefined.bin.

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The patch-match.cfg entries this run takes: names, then index range, then shard.
std::vector<PatchMatchEntry> SelectEntries(const std::vector<PatchMatchEntry>& all, const StereoOptions& options,
                                           const Workspace& workspace) {
  std::vector<PatchMatchEntry> entries;
  if (!options.image_names.empty()) {
    std::set<std::string> wanted(options.image_names.begin(), options.image_names.end());
    for (const auto& name : wanted) {
      if (!workspace.HasView(name)) {
        throw std::runtime_error("--image_names: no image named " + QuotedName(name) + " in " + workspace.path());
      }
    }
    for (const auto& entry : all) {
      if (wanted.count(entry.reference)) entries.push_back(entry);
    }
  } else {
    entries = all;
  }
  const int end = options.last_view < 0 ? static_cast<int>(entries.size())
                                        : std::min<int>(options.last_view, static_cast<int>(entries.size()));
  std::vector<PatchMatchEntry> ranged;
  for (int i = options.first_view; i < end; ++i) ranged.push_back(entries[i]);
  std::vector<PatchMatchEntry> sharded;
  for (size_t i = 0; i < ranged.size(); ++i) {
    if (static_cast<int>(i % options.shard_count) == options.shard_index) sharded.push_back(ranged[i]);
  }
  if (sharded.empty() && !ranged.empty()) {
    // More array tasks than views: an empty shard is a normal task (a Slurm fusion job waits on afterok).
    std::cout << "Shard " << options.shard_index << "/" << options.shard_count << " has no views (" << ranged.size()
              << " selected in all): nothing to do" << std::endl;
    return sharded;
  }
  if (sharded.empty()) {
    std::ostringstream why;
    why << workspace.PatchMatchConfigPath() << ": the options select no views (" << entries.size()
        << " entries";
    if (!options.image_names.empty()) why << " named by --image_names";
    why << ", --first_view " << options.first_view << ", --last_view " << options.last_view << ", --shard "
        << options.shard_index << "/" << options.shard_count << ")";
    throw std::runtime_error(why.str());
  }
  return sharded;
}

// Why the view's photometric maps cannot be trusted ("" when all three read back: header, size, finite
// values, and one size for all), so that a resumed run recomputes a truncated or corrupt map.
// The SHA-256 of the network's base weights ("" for a method without weights, or when the file is missing: creating
// the method then says what is wrong).
std::string WeightsSha256(const StereoOptions& options) {
  if (options.method != "point_mvsnet") return "";
  const std::string path = options.weights_path.empty() ? ShippedWeightsPath() : options.weights_path;
  if (!fs::is_regular_file(path)) return "";
  return FileSha256(path);
}

MapRecord ViewMapRecord(const Workspace& workspace, const StereoViewPlan& plan, const StereoOptions& options,
                        const std::string& weights_sha256) {
  const View& view = workspace.view(plan.view_index);
  const cv::Size size = NetworkImageSize(view.width, view.height, options.max_image_size);
  StereoViewSettings settings;
  settings.width = size.width;
  settings.height = size.height;
  for (const ScoredView& source : plan.sources) settings.sources.push_back(source.name);
  settings.depth_min = plan.range.min;
  settings.depth_max = plan.range.max;
  return StereoMapRecord(options, weights_sha256, settings);
}

bool IsImportRecord(const std::optional<MapRecord>& record) {
  return record && record->Get("made_by") == kImportRecordMaker;
}

// Whether the view's maps came from import_depth_maps (its record says so): they are kept, not recomputed.
bool HasImportedMaps(const Workspace& workspace, const std::string& name) {
  try {
    return IsImportRecord(ReadMapRecord(MapRecordPath(workspace, name)));
  } catch (const std::exception&) {
    return false;  // a damaged record: the maps are recomputed, and ProblemWithViewMaps says why
  }
}

// "" when the view's maps are whole and were made as `wanted` says (its record), else why not. Imported maps
// (import_depth_maps) count as made when their depth and normal maps are whole: no confidence map comes with them.
std::string ProblemWithViewMaps(const Workspace& workspace, const std::string& name, const MapRecord& wanted) {
  const std::string depth_path = workspace.DepthMapPath(name, "photometric");
  const std::string normal_path = workspace.NormalMapPath(name, "photometric");
  const std::string confidence_path = workspace.ConfidenceMapPath(name);
  const std::string record_path = MapRecordPath(workspace, name);
  std::optional<MapRecord> record;
  try {
    record = ReadMapRecord(record_path);
  } catch (const std::exception& error) {
    return error.what();
  }
  const bool imported = IsImportRecord(record);
  for (const std::string& path : {depth_path, normal_path, confidence_path}) {
    if (imported && path == confidence_path) continue;
    if (!fs::exists(path)) return path + ": missing";
  }
  try {
    const MatFile depth = ReadMatFile(depth_path, 1);
    std::vector<std::pair<std::string, MatFile>> maps;
    maps.emplace_back(normal_path, ReadMatFile(normal_path, 3));
    if (!imported) maps.emplace_back(confidence_path, ReadMatFile(confidence_path, 2));
    // The filter's further candidates, where this view has them: a damaged one would stop the filter. The sweep
    // candidates are numbered without gaps, so the first missing one ends them.
    const std::string unrefined_path = workspace.DepthMapPath(name, kUnrefinedCandidateType);
    if (fs::exists(unrefined_path)) maps.emplace_back(unrefined_path, ReadMatFile(unrefined_path, 1));
    for (size_t k = 0;; ++k) {
      const std::string path = workspace.DepthMapPath(name, SweepCandidateType(k));
      if (!fs::exists(path)) break;
      maps.emplace_back(path, ReadMatFile(path, 1));
    }
    for (const auto& [path, map] : maps) {
      if (map.width() != depth.width() || map.height() != depth.height()) {
        return path + ": is " + std::to_string(map.width()) + "x" + std::to_string(map.height()) +
               " but its depth map is " + std::to_string(depth.width()) + "x" + std::to_string(depth.height());
      }
    }
  } catch (const std::exception& error) {
    return error.what();
  }
  if (imported) return "";
  if (!record) return record_path + ": missing (what made the maps is unknown)";
  const std::string differences = record->DifferencesTo(wanted);
  if (!differences.empty()) return "its maps were made with other settings: " + differences;
  return "";
}

// The settings that made the maps of `names` differ between two views (shards run with other options): "" when
// they agree, else the two views and what differs. Per-view settings (sources, range, size) and imported maps
// are not compared.
std::string MixedMapSettings(const Workspace& workspace, const std::vector<std::string>& names) {
  std::optional<std::pair<std::string, MapRecord>> first;
  for (const std::string& name : names) {
    std::optional<MapRecord> record;
    try {
      record = ReadMapRecord(MapRecordPath(workspace, name));
    } catch (const std::exception&) {
      continue;
    }
    if (!record || record->Get("made_by") != kStereoRecordMaker) continue;
    for (const char* key : {"sources", "depth_range", "image_size"}) record->values.erase(key);
    if (!first) {
      first.emplace(name, *record);
      continue;
    }
    const std::string differences = first->second.DifferencesTo(*record);
    if (!differences.empty()) {
      return "the maps of " + QuotedName(first->first) + " and " + QuotedName(name) +
             " were made with different settings (" + differences +
             "): recompute one set with the other's options (--overwrite 1 --image_names ...) before filtering";
    }
  }
  return "";
}

bool HasPhotometricDepth(const Workspace& workspace, const std::string& name) {
  return fs::exists(workspace.DepthMapPath(name, "photometric"));
}

// Each output folder takes a file: checked by writing one, since permissions, read-only mounts and quotas
// show only then (and root ignores the permission bits).
void CheckOutputFoldersWritable(const Workspace& workspace) {
  for (const char* folder : {"", "depth_maps", "normal_maps", "confidence_maps"}) {
    const fs::path path = fs::path(workspace.StereoPath()) / folder;
    std::error_code error;
    fs::create_directories(path, error);
    if (error || !fs::is_directory(path)) {
      throw std::runtime_error(path.string() + ": cannot create the output folder (" +
                               (error ? error.message() : std::string("a file is in the way")) + ")");
    }
    const fs::path probe = path / (".write_test." + std::to_string(::getpid()));
    {
      std::ofstream file(probe, std::ios::binary | std::ios::trunc);
      file << "probe";
      file.flush();
      if (!file) {
        file.close();
        fs::remove(probe, error);
        throw std::runtime_error(path.string() + ": the output folder is not writable (read-only, full, or "
                                 "no permission); nothing was written");
      }
    }
    fs::remove(probe, error);
  }
}

DepthEstimatorOptions EstimatorOptions(const StereoOptions& options) {
  DepthEstimatorOptions estimator;
  estimator.network.num_depth_planes = options.num_depth_planes;
  estimator.network.UseTestSchedule(options.num_iterations);
  if (!options.flow_step_fractions.empty())  // sizes checked by StereoOptions::Check
    estimator.network.flow_step_fractions = options.FlowStepFractions();
  estimator.max_image_size = options.max_image_size;
  estimator.coarse_max_image_size = options.coarse_max_image_size;
  estimator.drop_worst_sources = options.drop_worst_sources;
  estimator.num_threads = options.num_threads < 0 ? 0 : options.num_threads;
  estimator.fused_kernels = options.fused_kernels;
  estimator.bfloat16 = options.bfloat16;
  estimator.use_cuda = options.device != "cpu";
  estimator.cuda_device_index = options.CudaDeviceIndex();
  estimator.foveation = options.foveated ? FoveationMode::kAuto : FoveationMode::kNone;
  estimator.Check();
  return estimator;
}

DepthMethodOptions MethodOptions(const StereoOptions& options) {
  DepthMethodOptions method;
  method.network = EstimatorOptions(options);
  method.weights_path = options.weights_path.empty() ? ShippedWeightsPath() : options.weights_path;
  method.sweep = options.plane_sweep;
  method.sweep.num_planes = options.SweepNumPlanes();
  return method;
}

StatisticsAdaptationOptions AdaptationOptions(const StereoOptions& options, const std::string& base_weights_path) {
  StatisticsAdaptationOptions adaptation;
  adaptation.base_weights_path = base_weights_path;
  adaptation.num_depth_planes = options.num_depth_planes;
  adaptation.num_iterations = options.num_iterations;
  if (!options.flow_step_fractions.empty()) adaptation.flow_step_fractions = options.FlowStepFractions();
  adaptation.max_image_size = options.max_image_size;
  adaptation.coarse_max_image_size = options.coarse_max_image_size;
  adaptation.max_views = options.adapt_max_views;
  adaptation.crop_share = options.adapt_crop_share;
  adaptation.chunk_points = options.adapt_chunk_points;
  adaptation.modules = options.adapt_modules;
  adaptation.num_threads = options.num_threads < 0 ? 0 : options.num_threads;
  adaptation.device = options.device;
  adaptation.samples.plan = options.ViewPlanOptions();
  adaptation.samples.plan.allow_missing_files = true;  // views without images are left out, not fatal
  return adaptation;
}

// The plane sweep candidates of a view, one per entry of `candidates` (SweepCandidateType's order), in one pass
// that shares the warps (PlaneSweepStereoWindows) while what it holds fits in kMaxSharedSweepBytes, else one
// pass per window. Two entries whose windows round to one size at this image size share one sweep.
constexpr size_t kMaxSharedSweepBytes = size_t{1} << 30;
std::vector<DepthEstimate> SweepCandidates(const InputView& reference, const std::vector<InputView>& sources,
                                           const DepthRange& range, const View& view, const StereoOptions& options,
                                           const std::vector<PlaneSweepOptions>& candidates) {
  if (candidates.empty()) return {};
  const cv::Size size = NetworkImageSize(view.width, view.height, options.max_image_size);
  std::vector<int> radii;     // distinct, in order of first use
  std::vector<size_t> which;  // per candidate, its entry of radii
  for (const PlaneSweepOptions& candidate : candidates) {
    const int radius = candidate.WindowRadiusFor(size);
    const size_t k = std::find(radii.begin(), radii.end(), radius) - radii.begin();
    if (k == radii.size()) radii.push_back(radius);
    which.push_back(k);
  }
  std::vector<DepthEstimate> unique;
  if (PlaneSweepPassBytes(size, candidates.front(), radii.size()) <= kMaxSharedSweepBytes) {
    unique = EstimateByPlaneSweepWindows(reference, sources, range.min, range.max, candidates.front(), radii,
                                         options.max_image_size);
  } else {
    for (const int radius : radii) {
      unique.push_back(EstimateByPlaneSweepWindows(reference, sources, range.min, range.max, candidates.front(),
                                                   {radius}, options.max_image_size).front());
    }
  }
  std::vector<DepthEstimate> sweeps;
  std::vector<bool> reported(radii.size(), false);
  for (const size_t k : which) {
    DepthEstimate& sweep = sweeps.emplace_back(unique[k]);
    if (reported[k]) sweep.stages.clear();  // one sweep, its time counted once
    reported[k] = true;
  }
  return sweeps;
}

struct WrittenMaps {
  size_t num_valid = 0;
  int width = 0, height = 0;
  double refinement_seconds = 0, refined_fraction = 0;  // of the photometric refinement, when it ran
};

// Confidence, normals, candidates and `record` first, depth last (the old depth map removed before them): a view
// counts as done only once its depth map exists, and every file is renamed into place whole. `refine`: the method's
// maps get the photometric refinement.
// `sweeps`: the plane sweep's estimates of the same view, written as the filter's further candidates
// SweepCandidateType(first_sweep), SweepCandidateType(first_sweep + 1), ...
WrittenMaps WriteViewMaps(const Workspace& workspace, const View& view, const DepthEstimate& estimate,
                          const StereoOptions& options, bool refine, const InputView& reference,
                          const std::vector<InputView>& sources, const std::vector<DepthEstimate>& sweeps,
                          size_t first_sweep, const MapRecord& record) {
  // A run killed before the new depth map leaves none, so the next run recomputes the view: the record below must
  // never sit beside an older depth map.
  fs::remove(workspace.DepthMapPath(view.name, "photometric"));
  MatFile depth(estimate.width, estimate.height, 1);
  MatFile confidence(estimate.width, estimate.height, 2);
  for (int r = 0; r < estimate.height; ++r) {
    for (int c = 0; c < estimate.width; ++c) {
      const size_t i = static_cast<size_t>(r) * estimate.width + c;
      const float d = estimate.depth[i];
      depth.at(r, c) = std::isfinite(d) && d > 0 ? d : 0.0f;
      const float coarse = estimate.coarse_confidence[i], flow = estimate.flow_confidence[i];
      confidence.at(r, c, 0) = std::isfinite(coarse) ? coarse : 0.0f;
      confidence.at(r, c, 1) = std::isfinite(flow) ? flow : 0.0f;
    }
  }
  if (options.upsample_maps) {
    const cv::Size size = NetworkImageSize(view.width, view.height, options.max_image_size);
    if (size.width > depth.width()) {
      depth = UpsampleDepthMap(depth, size.width, size.height);
      confidence = ResizeNearest(confidence, size.width, size.height);
    }
  }
  WrittenMaps written;
  const std::string unrefined_path = workspace.DepthMapPath(view.name, kUnrefinedCandidateType);
  std::optional<MatFile> unrefined;
  if (refine && options.refinement.Enabled()) {
    if (options.keep_unrefined) unrefined = depth;
    const auto start = std::chrono::steady_clock::now();
    cv::Mat map(depth.height(), depth.width(), CV_32F, depth.data().data());
    const PhotometricRefinementResult refined =
        RefineDepthMapPhotometrically(reference, sources, map, options.refinement);
    refined.depth.copyTo(map);  // map shares depth's pixels
    if (unrefined) {  // a dropped depth must not come back as the filter's other candidate
      cv::Mat(unrefined->height(), unrefined->width(), CV_32F, unrefined->data().data()).setTo(0.0f, map == 0);
    }
    written.refinement_seconds = SecondsSince(start);
    written.refined_fraction = refined.changed_fraction;
  }
  if (options.filter) {
    PhotometricFilterOptions photometric;
    photometric.min_confidence = options.min_confidence;
    ApplyPhotometricFilter(confidence, photometric, &depth, workspace.ConfidenceMapPath(view.name));
    if (unrefined) {
      ApplyPhotometricFilter(confidence, photometric, &*unrefined, workspace.ConfidenceMapPath(view.name));
    }
  }
  const MapCamera camera = MapCamera::FromView(view, depth.width(), depth.height());
  MatFile normals = ComputeNormalMap(depth, camera.K, options.geometric.normals);
  written.width = depth.width();
  written.height = depth.height();
  for (float d : depth.data()) written.num_valid += d > 0;
  WriteMatFile(workspace.ConfidenceMapPath(view.name), confidence);
  for (size_t k = 0; k < sweeps.size(); ++k) {
    const DepthEstimate& sweep = sweeps[k];
    MatFile sweep_depth(sweep.width, sweep.height, 1);
    for (size_t i = 0; i < sweep.depth.size(); ++i) {
      const float d = sweep.depth[i];
      sweep_depth.data()[i] = std::isfinite(d) && d > 0 ? d : 0.0f;
    }
    if (sweep_depth.width() != depth.width() || sweep_depth.height() != depth.height()) {
      sweep_depth = ResizeNearest(sweep_depth, depth.width(), depth.height());
    }
    WriteMatFile(workspace.DepthMapPath(view.name, SweepCandidateType(first_sweep + k)), sweep_depth);
  }
  // Stale ones of an earlier run with other sweeps would become the filter's candidates.
  for (size_t k = 0; k < first_sweep; ++k) fs::remove(workspace.DepthMapPath(view.name, SweepCandidateType(k)));
  for (size_t k = first_sweep + sweeps.size(); fs::exists(workspace.DepthMapPath(view.name, SweepCandidateType(k)));
       ++k) {
    fs::remove(workspace.DepthMapPath(view.name, SweepCandidateType(k)));
  }
  if (unrefined) {
    WriteMatFile(unrefined_path, *unrefined);
  } else {
    fs::remove(unrefined_path);  // a stale one from an earlier run would become the filter's candidate
  }
  WriteMatFile(workspace.NormalMapPath(view.name, "photometric"), normals);
  WriteMapRecord(MapRecordPath(workspace, view.name), record);
  WriteMatFile(workspace.DepthMapPath(view.name, "photometric"), depth);
  return written;
}

std::string JoinNames(const std::vector<ScoredView>& views) {
  std::ostringstream out;
  for (size_t i = 0; i < views.size(); ++i) out << (i ? ", " : "") << views[i].name;
  return out.str();
}

}  // namespace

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
  require(plane_sweep.window_radius >= 1 || plane_sweep.window_radius == -1,
          "--PlaneSweep.window_radius must be -1 (3 % of the image's side) or >= 1");
  try {  // the library's rules, with the option's name: each field is --PlaneSweep.semi_global_<field>
    plane_sweep.semi_global_options.Check();
  } catch (const std::invalid_argument& error) {
    const std::string prefix = "SemiGlobalOptions: ";
    std::string what = error.what();
    if (what.rfind(prefix, 0) == 0) what = "--PlaneSweep.semi_global_" + what.substr(prefix.size());
    throw std::invalid_argument(what);
  }
  for (const double share : extra_sweep_window_shares) {
    require(share > 0 && share < 0.5, "--PatchMatchStereo.sweep_candidate_extra_window_shares: each share must be "
                                      "in (0, 0.5), got " + std::to_string(share));
  }
  for (const double share : plane_sweep_extra_window_shares) {
    require(share > 0 && share < 0.5, "--PlaneSweep.extra_window_shares: each share must be in (0, 0.5), got " +
                                          std::to_string(share));
  }
  require(plane_sweep_extra_window_shares.empty() || method == "plane_sweep",
          "--PlaneSweep.extra_window_shares needs --PatchMatchStereo.method plane_sweep (the network's further sweeps "
          "are --PatchMatchStereo.sweep_candidate_extra_window_shares)");
  require(workspace_format == "COLMAP", "--workspace_format: only COLMAP is supported, got '" + workspace_format + "'");
  CheckImageSizeLimit(max_image_size, "patch_match_stereo", "--PatchMatchStereo.max_image_size");
  CheckImageSizeLimit(coarse_max_image_size, "patch_match_stereo", "--PointMVSNet.coarse_max_image_size");
  require(num_source_views >= 1, "--PointMVSNet.num_source_views must be >= 1");
  require(adapt_max_views >= 1, "--PointMVSNet.adapt_max_views must be >= 1");
  require(adapt_chunk_points == 0 || adapt_chunk_points >= 1000, "--PointMVSNet.adapt_chunk_points must be 0 or >= 1000");
  for (const std::string& module : adapt_modules) {
    require(module == "coarse_feature" || module == "flow_feature" || module == "volume_unet" || module == "point_flow",
            "--PointMVSNet.adapt_modules: unknown part '" + module +
                "' (coarse_feature, flow_feature, volume_unet or point_flow)");
  }
  require(num_depth_planes >= 8 && num_depth_planes % 8 == 0, "--PointMVSNet.num_depth_planes must be a multiple of 8");
  require(plane_sweep_num_planes == -1 || plane_sweep_num_planes >= 2, "--PlaneSweep.num_planes must be -1 or >= 2");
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

std::vector<double> StereoOptions::FlowStepFractions() const {
  return ParseNumberList(flow_step_fractions, "patch_match_stereo", "--PointMVSNet.flow_step_fractions");
}

size_t StereoReport::Count(StereoViewReport::Status status) const {
  size_t count = 0;
  for (const auto& view : views) count += view.status == status;
  return count;
}

int StereoReport::ExitCode() const {
  const bool incomplete = Count(StereoViewReport::Status::kFailed) > 0 || !geometric_filter_error.empty() ||
                          !views_without_maps.empty() || (geometric_filter_ran && num_geometric_depths == 0);
  return incomplete ? 2 : 0;
}

namespace {

using ViewPlan = StereoViewPlan;

ViewPlan PlanView(const Workspace& workspace, const PatchMatchEntry& entry, const StereoOptions& options) {
  return PlanStereoView(workspace, entry, options.ViewPlanOptions());
}

std::string ViewLockPath(const Workspace& workspace, const std::string& name) {
  return (fs::path(workspace.StereoPath()) / "locks" / (name + ".lock")).string();
}

// Why the last run that tried a view failed: written when a view fails and removed when its maps are written, so
// that the run completing the workspace (another shard, a later range) counts it as failed, not as pending.
std::string FailureRecordPath(const Workspace& workspace, const std::string& name) {
  return (fs::path(workspace.StereoPath()) / "failed" / (name + ".txt")).string();
}

void RecordFailure(const Workspace& workspace, const std::string& name, const std::string& reason) {
  const fs::path path = FailureRecordPath(workspace, name);
  fs::create_directories(path.parent_path());
  WriteFileAtomically(path.string(), reason + "\n");
}

// The recorded reason, or "" when the view has no failure record.
std::string RecordedFailure(const Workspace& workspace, const std::string& name) {
  const std::string path = FailureRecordPath(workspace, name);
  if (!fs::is_regular_file(path)) return "";
  std::string reason = ReadFileContents(path);
  while (!reason.empty() && (reason.back() == '\n' || reason.back() == '\r')) reason.pop_back();
  return reason.empty() ? "failed in an earlier run" : reason;
}

std::string JoinFirst(const std::vector<std::string>& names, size_t limit) {
  std::ostringstream out;
  for (size_t i = 0; i < names.size() && i < limit; ++i) out << (i ? ", " : "") << names[i];
  if (names.size() > limit) out << ", ... (" << names.size() - limit << " more)";
  return out.str();
}

// Whether every listed view has geometric maps that read back and are no older than any photometric depth
// map (which the filter reads); `num_depths` gets their valid depths.
// The geometric maps of `names` read back whole (the filter record says what made them); counts their depths.
bool GeometricMapsReadBack(const Workspace& workspace, const std::vector<std::string>& names, size_t* num_depths) {
  *num_depths = 0;
  for (const std::string& name : names) {
    const std::string depth_path = workspace.DepthMapPath(name, "geometric");
    const std::string normal_path = workspace.NormalMapPath(name, "geometric");
    if (!fs::exists(depth_path) || !fs::exists(normal_path)) return false;
    try {
      const MatFile depth = ReadMatFile(depth_path, 1);
      const MatFile normals = ReadMatFile(normal_path, 3);
      if (normals.width() != depth.width() || normals.height() != depth.height()) return false;
      for (float d : depth.data()) *num_depths += d > 0;
    } catch (const std::exception&) {
      return false;
    }
  }
  return true;
}

// The end of every run: when no view is left to other runs, filter every view that has maps (whichever run
// gets here last does it, so shards and ranges need no final step) and list them in fusion.cfg.
void FinishWorkspace(const Workspace& workspace, const std::vector<PatchMatchEntry>& all_entries,
                     const std::map<std::string, ViewPlan>& plans, const std::set<std::string>& selected,
                     const std::set<std::string>& busy, const StereoOptions& options, StereoReport* report) {
  // One run at a time: shards that finish together would otherwise filter twice.
  const FileLock lock = FileLock::Acquire((fs::path(workspace.StereoPath()) / "locks" / "workspace.lock").string());
  std::vector<size_t> with_maps;  // view indices
  std::set<std::string> names_with_maps;
  std::vector<std::string> pending, without_maps;
  for (const PatchMatchEntry& entry : all_entries) {
    const ViewPlan& plan = plans.at(entry.reference);
    if (HasPhotometricDepth(workspace, entry.reference)) {
      with_maps.push_back(plan.view_index);
      names_with_maps.insert(entry.reference);
    } else if (!plan.problem.empty()) {
      if (!plan.allowed_missing) without_maps.push_back(entry.reference + ": " + plan.problem);
    } else if (busy.count(entry.reference)) {
      pending.push_back(entry.reference);
    } else if (const std::string failure = RecordedFailure(workspace, entry.reference); !failure.empty()) {
      // Failed in this run or in another: no run will make it by waiting, so it does not hold the workspace up.
      without_maps.push_back(entry.reference + ": failed: " + failure);
    } else if (!selected.count(entry.reference)) {
      pending.push_back(entry.reference);
    }
  }
  // Views no run can make count against the run that completes the workspace, not against a shard that did
  // its own part.
  if (pending.empty()) report->views_without_maps = without_maps;
  if (!pending.empty()) {
    report->geometric_filter_note =
        std::to_string(pending.size()) + " views have no maps yet (" + JoinFirst(pending, 5) +
        "): they belong to other runs (shards, --first_view ranges) or one is computing them; the run that "
        "completes the last of them filters every view and writes fusion.cfg";
    return;
  }
  std::sort(with_maps.begin(), with_maps.end());
  std::vector<std::string> names;
  for (const size_t index : with_maps) names.push_back(workspace.view(index).name);
  if (names.empty()) return;  // nothing to filter or fuse
  if (const std::string mixed = MixedMapSettings(workspace, names); !mixed.empty()) {
    report->geometric_filter_error = mixed;
    return;
  }
  if (!options.geom_consistency) {
    report->fused_views = WriteWorkspaceFusionConfig(workspace, "photometric", names);
    report->fusion_input_type = "photometric";
    return;
  }
  const bool computed = report->Count(StereoViewReport::Status::kDone) > 0;
  GeometricFilterOptions geometric = options.geometric;
  geometric.image_names = names;
  geometric.input_type = "photometric";
  geometric.output_type = "geometric";
  geometric.use_photometric_filter = false;  // the photometric maps were filtered when written
  // Up to date: made from these photometric maps (their digests) by a filter with these options (its record).
  const std::string other_options = computed ? "" : FilterRecordMismatch(workspace, geometric, names);
  if (!computed && other_options.empty() && GeometricMapsReadBack(workspace, names, &report->num_geometric_depths)) {
    std::cout << "\nGeometric maps of all " << names.size() << " views are up to date" << std::endl;
  } else {
    if (!other_options.empty()) std::cout << "\nRe-filtering: " << other_options << std::endl;
    std::cout << "\nGeometric consistency filter (" << names.size() << " views)" << std::endl;
    try {
      report->num_geometric_depths = 0;
      for (const auto& view : GeometricFilter(workspace, geometric).views) report->num_geometric_depths += view.num_kept;
    } catch (const std::exception& error) {
      report->geometric_filter_error = error.what();
      return;
    }
  }
  report->geometric_filter_ran = true;
  report->fused_views = WriteWorkspaceFusionConfig(workspace, "geometric", names);
  report->fusion_input_type = "geometric";
  // Views checked against fewer sources than the network used, because some have no maps.
  if (names.size() < all_entries.size()) {
    for (const std::string& name : names) {
      std::vector<std::string> without;
      for (const ScoredView& source : plans.at(name).sources) {
        if (!names_with_maps.count(source.name)) without.push_back(source.name);
      }
      if (!without.empty()) {
        report->views_missing_sources.push_back(name + ": its sources " + JoinFirst(without, 5) +
                                                " have no maps (filtered against the others)");
      }
    }
  }
}

}  // namespace

StereoReport RunStereo(const StereoOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  // Images are checked below for the views this run needs: a missing image elsewhere is no reason to stop.
  const Workspace workspace(options.workspace_path, /*check_images=*/false);
  if (!fs::is_directory(workspace.StereoPath())) {
    throw std::runtime_error(workspace.StereoPath() + ": missing stereo/ folder; is this a dense workspace "
                             "written by `colmap image_undistorter --output_type COLMAP`?");
  }
  // Everything that can stop the run is checked before the first map is written.
  CheckOutputFoldersWritable(workspace);
  const std::vector<PatchMatchEntry> all_entries = workspace.ReadPatchMatchEntries();
  const std::vector<PatchMatchEntry> entries = SelectEntries(all_entries, options, workspace);
  std::map<std::string, ViewPlan> plans;  // every view of patch-match.cfg
  for (const PatchMatchEntry& entry : all_entries) plans.emplace(entry.reference, PlanView(workspace, entry, options));
  // What each view's maps must have been made with to count as done (stereo_map_record.h).
  const std::string weights_sha256 = WeightsSha256(options);
  std::map<std::string, MapRecord> wanted_records;
  for (const PatchMatchEntry& entry : entries) {
    wanted_records.emplace(entry.reference, ViewMapRecord(workspace, plans.at(entry.reference), options, weights_sha256));
  }
  std::map<std::string, std::string> map_problems;  // this run's views: why their maps must be (re)computed
  for (const PatchMatchEntry& entry : entries) {
    map_problems[entry.reference] =
        options.overwrite ? "--overwrite 1"
                          : ProblemWithViewMaps(workspace, entry.reference, wanted_records.at(entry.reference));
  }
  const auto needs_work = [&](const std::string& name) { return !map_problems.at(name).empty(); };
  std::set<std::string> missing_images;
  for (const PatchMatchEntry& entry : entries) {
    if (!needs_work(entry.reference) || options.allow_missing_files) continue;
    for (const std::string& path : plans.at(entry.reference).missing_images) missing_images.insert(path);
  }
  if (!missing_images.empty()) {
    throw std::runtime_error(std::to_string(missing_images.size()) + " images the selected views need are missing: " +
                             JoinFirst({missing_images.begin(), missing_images.end()}, 5) +
                             " (--PatchMatchStereo.allow_missing_files 1 skips the views and sources without images)");
  }
  if (options.check_memory) {
    // The view that needs most decides; the machine is read once, before any work.
    const MachineMemory memory = ReadMachineMemory();
    int64_t worst_bytes = -1;
    std::string worst_problem;
    for (const PatchMatchEntry& entry : entries) {
      const ViewPlan& plan = plans.at(entry.reference);
      if (!needs_work(entry.reference) || !plan.problem.empty()) continue;
      const View& view = workspace.views()[plan.view_index];
      const int num_views = 1 + static_cast<int>(plan.sources.size());
      const int64_t bytes = EstimateViewPeakBytes(options, view.width, view.height, num_views);
      if (bytes <= worst_bytes) continue;
      worst_bytes = bytes;
      worst_problem = ViewMemoryProblem(options, entry.reference, view.width, view.height, num_views, memory);
    }
    if (!worst_problem.empty()) throw std::runtime_error(worst_problem);
  }
  if (options.method == "point_mvsnet") {
    const int num_cuda = DepthEstimator::NumCudaDevices();
    if (options.device == "cuda" && num_cuda == 0) {
      throw std::runtime_error("--PointMVSNet.device cuda: there is no CUDA device here (this build's LibTorch "
                               "is for the CPU, or no GPU is visible); use --PointMVSNet.device cpu or auto");
    }
    if (options.device != "cpu" && num_cuda > 0 && options.CudaDeviceIndex() >= num_cuda) {
      throw std::runtime_error("--PatchMatchStereo.gpu_index " + options.gpu_index + ": there are only " +
                               std::to_string(num_cuda) + " CUDA devices");
    }
    if (options.gpu_index != "-1" && options.device == "auto" && num_cuda == 0) {
      std::cout << "No CUDA device here: --PatchMatchStereo.gpu_index " << options.gpu_index
                << " has no effect, the network runs on the CPU" << std::endl;
    }
  }
  StereoReport report;
  report.num_removed_temporaries = RemoveStaleTemporaryFiles(workspace.StereoPath());
  if (report.num_removed_temporaries > 0) {
    std::cout << "Removed " << report.num_removed_temporaries << " temporary files of interrupted runs" << std::endl;
  }

  // The network is loaded once, before the first view, unless every view is done already; a bad weights
  // file is a problem of the whole run, not of one view.
  std::unique_ptr<DepthMethod> method;
  const bool needs_method = std::any_of(entries.begin(), entries.end(), [&](const PatchMatchEntry& entry) {
    return needs_work(entry.reference) && plans.at(entry.reference).problem.empty();
  });
  // The sweeps' options (SweepCandidateType's order). With method plane_sweep and further windows, the first is the
  // method's own sweep: all are computed in one pass, the first becomes the view's map, the others its candidates.
  std::vector<PlaneSweepOptions> sweep_candidate_options;
  const bool sweep_is_method = options.method == "plane_sweep";
  if (needs_method) {
    DepthMethodOptions method_options = MethodOptions(options);
    method = CreateDepthMethod(options.method, method_options);  // the base weights checked, with its messages
    if (options.adapt_statistics && options.method == "point_mvsnet") {
      method_options.weights_path =
          AdaptStatisticsToWorkspace(options.workspace_path, AdaptationOptions(options, method_options.weights_path))
              .weights_path;
      method = CreateDepthMethod(options.method, method_options);
    }
    std::cout << method->Description() << std::endl;
    const std::vector<double>& extra_shares =
        sweep_is_method ? options.plane_sweep_extra_window_shares : options.extra_sweep_window_shares;
    if (sweep_is_method ? !extra_shares.empty() : options.sweep_candidate) {
      PlaneSweepOptions sweep = MethodOptions(options).sweep;
      sweep_candidate_options.push_back(sweep);
      for (const double share : extra_shares) {
        sweep.window_radius = -1;
        sweep.window_share = share;
        sweep_candidate_options.push_back(sweep);
      }
      for (size_t k = sweep_is_method ? 1 : 0; k < sweep_candidate_options.size(); ++k) {
        std::cout << "Further candidate " << SweepCandidateType(k) << ": "
                  << PlaneSweepDescription(sweep_candidate_options[k]) << std::endl;
      }
    }
  }

  std::set<std::string> selected, busy;
  for (size_t i = 0; i < entries.size(); ++i) {
    const ViewPlan& plan = plans.at(entries[i].reference);
    const View& view = workspace.view(plan.view_index);
    selected.insert(view.name);
    std::cout << "\nProcessing view " << i + 1 << " / " << entries.size() << " for " << view.name << std::endl;
    StereoViewReport view_report;
    view_report.name = view.name;
    const auto view_start = std::chrono::steady_clock::now();
    const auto finish = [&](StereoViewReport::Status status, const std::string& message) {
      view_report.status = status;
      view_report.message = message;
      report.views.push_back(view_report);
    };
    if (!needs_work(view.name)) {
      std::cout << (HasImportedMaps(workspace, view.name) ? "  Skipped: its maps were imported (import_depth_maps; "
                                                            "--overwrite 1 recomputes them)"
                                                          : "  Skipped: its maps exist (--overwrite 1 recomputes them)")
                << std::endl;
      finish(StereoViewReport::Status::kSkipped, "maps exist");
      continue;
    }
    if (plan.allowed_missing) {
      std::cout << "  Skipped: " << plan.problem << " (--PatchMatchStereo.allow_missing_files)" << std::endl;
      finish(StereoViewReport::Status::kSkipped, plan.problem);
      continue;
    }
    if (!plan.problem.empty()) {
      std::cout << "  FAILED: " << plan.problem << std::endl;
      finish(StereoViewReport::Status::kFailed, plan.problem);
      continue;
    }
    // A concurrent run on the same folder (a resubmitted task, an overlapping range) may hold this view.
    std::optional<FileLock> view_lock = FileLock::TryAcquire(ViewLockPath(workspace, view.name));
    if (!view_lock) {
      std::cout << "  Skipped: another process is computing it" << std::endl;
      busy.insert(view.name);
      finish(StereoViewReport::Status::kBusy, "another process is computing it");
      continue;
    }
    const std::string problem = options.overwrite ? map_problems.at(view.name)
                                                  : ProblemWithViewMaps(workspace, view.name, wanted_records.at(view.name));
    if (problem.empty()) {
      std::cout << "  Skipped: its maps were written by another run meanwhile" << std::endl;
      finish(StereoViewReport::Status::kSkipped, "maps exist");
      continue;
    }
    // A view never computed has no depth map: nothing to say. Any other problem (a damaged map, a missing normal
    // or confidence map beside its depth map) is named, since the run replaces what is there.
    const bool never_computed = problem == workspace.DepthMapPath(view.name, "photometric") + ": missing";
    if (!options.overwrite && !never_computed) std::cout << "  Recomputing: " << problem << std::endl;
    try {
      std::vector<ScoredView> sources_used = plan.sources;
      std::cout << "  Sources: " << JoinNames(sources_used) << "\n  Depth range: [" << plan.range.min << ", "
                << plan.range.max << "]";
      if (plan.range.num_points > 0) std::cout << " from " << plan.range.num_points << " sparse points";
      std::cout << std::endl;
      if (plan.range.num_view_points > 0 && plan.range.num_points_inside == 0) {
        std::cout << "  WARNING: the range holds none of the view's " << plan.range.num_view_points
                  << " sparse points (their depths " << plan.range.view_points_min << " to "
                  << plan.range.view_points_max
                  << "): check --PatchMatchStereo.depth_min / depth_max against the scene" << std::endl;
      }

      const InputView reference = ReadWorkspaceView(view);
      std::vector<InputView> sources;
      for (const auto& source : sources_used) sources.push_back(ReadWorkspaceView(workspace.view(source.view_index)));
      std::vector<DepthEstimate> sweeps =
          SweepCandidates(reference, sources, plan.range, view, options, sweep_candidate_options);
      DepthEstimate estimate;
      size_t first_sweep = 0;
      if (sweep_is_method && !sweeps.empty()) {
        estimate = std::move(sweeps.front());
        sweeps.erase(sweeps.begin());
        first_sweep = 1;
      } else {
        estimate = method->Estimate(reference, sources, plan.range.min, plan.range.max);
      }
      for (const DepthEstimate& sweep : sweeps) {
        estimate.stages.insert(estimate.stages.end(), sweep.stages.begin(), sweep.stages.end());
      }
      for (const auto& stage : estimate.stages) {
        std::cout << "  " << std::left << std::setw(15) << stage.name << std::right << std::fixed
                  << std::setprecision(3) << stage.seconds << " s" << std::defaultfloat;
        if (stage.points_full > 0 && stage.points_processed < stage.points_full) {
          std::cout << "  (" << stage.points_processed << " of " << stage.points_full << " points)";
        }
        std::cout << "\n";
      }
      const WrittenMaps written =
          WriteViewMaps(workspace, view, estimate, options, method->RefinedPhotometrically(), reference, sources,
                        sweeps, first_sweep, wanted_records.at(view.name));
      if (written.refinement_seconds > 0) {
        std::cout << "  " << std::left << std::setw(15) << "refinement" << std::right << std::fixed
                  << std::setprecision(3) << written.refinement_seconds << " s  (" << std::setprecision(1)
                  << 100 * written.refined_fraction << "% of the depths moved)" << std::defaultfloat << "\n";
      }
      view_report.num_valid = written.num_valid;
      std::cout << "  Wrote " << written.width << "x" << written.height << " maps, " << std::fixed
                << std::setprecision(1) << 100.0 * written.num_valid / (written.width * written.height)
                << "% valid" << std::defaultfloat << std::endl;
      view_report.status = StereoViewReport::Status::kDone;
      std::error_code ignored;
      fs::remove(FailureRecordPath(workspace, view.name), ignored);
    } catch (const std::exception& error) {
      view_report.status = StereoViewReport::Status::kFailed;
      view_report.message = dynamic_cast<const std::bad_alloc*>(&error) != nullptr
                                ? std::string("out of memory (") + error.what() +
                                      "); lower --PatchMatchStereo.max_image_size or --PointMVSNet.num_depth_planes"
                                : error.what();
      std::cout << "  FAILED: " << view_report.message << std::endl;
      RecordFailure(workspace, view.name, view_report.message);
    }
    view_report.seconds = SecondsSince(view_start);
    std::cout << "  Elapsed time: " << std::fixed << std::setprecision(3) << SecondsSince(start) / 60.0
              << " [minutes]" << std::defaultfloat << std::endl;
    report.views.push_back(view_report);
  }

  FinishWorkspace(workspace, all_entries, plans, selected, busy, options, &report);
  report.seconds = SecondsSince(start);
  return report;
}

void PrintStereoReport(const StereoReport& report) {
  std::cout << "\nSummary: " << report.Count(StereoViewReport::Status::kDone) << " views done, "
            << report.Count(StereoViewReport::Status::kSkipped) << " skipped, "
            << report.Count(StereoViewReport::Status::kBusy) << " left to a concurrent run, "
            << report.Count(StereoViewReport::Status::kFailed) << " failed" << std::endl;
  for (const auto& view : report.views) {
    if (view.status == StereoViewReport::Status::kFailed) {
      std::cout << "  failed: " << view.name << ": " << view.message << std::endl;
    } else if (view.status == StereoViewReport::Status::kSkipped && view.message != "maps exist") {
      std::cout << "  skipped: " << view.name << ": " << view.message << std::endl;
    }
  }
  for (const auto& line : report.views_without_maps) std::cout << "  no maps: " << line << std::endl;
  for (const auto& line : report.views_missing_sources) std::cout << "  " << line << std::endl;
  if (!report.geometric_filter_note.empty()) {
    std::cout << "Geometric filter deferred: " << report.geometric_filter_note << std::endl;
  }
  if (!report.geometric_filter_error.empty()) {
    std::cout << "Geometric filter FAILED: " << report.geometric_filter_error << std::endl;
  } else if (report.geometric_filter_ran) {
    std::cout << "Geometric maps: " << report.fused_views.size() << " views, " << report.num_geometric_depths
              << " depths kept" << (report.num_geometric_depths == 0 ? " (nothing to fuse)" : "") << std::endl;
  }
  if (!report.fusion_input_type.empty()) {
    std::cout << "fusion.cfg lists " << report.fused_views.size() << " views (" << report.fusion_input_type
              << " maps)" << std::endl;
  }
  std::cout << "Elapsed time: " << std::fixed << std::setprecision(3) << report.seconds / 60.0 << " [minutes]"
            << std::defaultfloat << std::endl;
}

}  // namespace mvs
