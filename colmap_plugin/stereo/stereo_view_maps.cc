// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/stereo_view_maps.h"

#include "colmap_plugin/formats/camera.h"
#include "colmap_plugin/formats/file_digest.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/stereo/shipped_files.h"
#include "colmap_plugin/stereo/stereo_map_record.h"
#include "fusion_bridge/depth_sampling.h"
#include "fusion_bridge/normals.h"
#include "fusion_bridge/photometric_filter.h"
#include "pointmvsnet/methods/depth_method.h"
#include "pointmvsnet/methods/photometric_refinement.h"
#include "pointmvsnet/methods/plane_sweep_method.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <utility>

namespace mvs {
namespace {

namespace fs = std::filesystem;

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool IsImportRecord(const std::optional<MapRecord>& record) {
  return record && record->Get("made_by") == kImportRecordMaker;
}

// What one pass of SweepCandidates may hold for its windows.
constexpr size_t kMaxSharedSweepBytes = size_t{1} << 30;

}  // namespace

std::string WeightsSha256(const StereoOptions& options) {
  if (!DepthMethodTraitsOf(options.method).learned) return "";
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
  const cv::Size network =
      NetworkImageSize(view.width, view.height, options.NetworkMaxImageSize(view.width, view.height));
  const cv::Size sweep = NetworkImageSize(view.width, view.height, options.SweepMaxImageSize(view.width, view.height));
  settings.network_width = network.width;
  settings.network_height = network.height;
  settings.sweep_width = sweep.width;
  settings.sweep_height = sweep.height;
  for (const ScoredView& source : plan.sources) settings.sources.push_back(source.name);
  settings.depth_min = plan.range.min;
  settings.depth_max = plan.range.max;
  return StereoMapRecord(options, weights_sha256, settings);
}

bool HasImportedMaps(const Workspace& workspace, const std::string& name) {
  try {
    return IsImportRecord(ReadMapRecord(MapRecordPath(workspace, name)));
  } catch (const std::exception&) {
    return false;  // a damaged record: the maps are recomputed, and ProblemWithViewMaps says why
  }
}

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
    const std::string unrefined_path = workspace.DepthMapPath(name, kUnrefinedMapKind);
    if (fs::exists(unrefined_path)) maps.emplace_back(unrefined_path, ReadMatFile(unrefined_path, 1));
    for (size_t k = 0;; ++k) {
      const std::string path = workspace.DepthMapPath(name, SweepMapKind(k));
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

std::vector<DepthEstimate> SweepCandidates(const InputView& reference, const std::vector<InputView>& sources,
                                           const DepthRange& range, const View& view, const StereoOptions& options,
                                           const std::vector<PlaneSweepOptions>& candidates) {
  if (candidates.empty()) return {};
  const int max_image_size = options.SweepMaxImageSize(view.width, view.height);
  const cv::Size size = NetworkImageSize(view.width, view.height, max_image_size);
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
                                         max_image_size);
  } else {
    for (const int radius : radii) {
      unique.push_back(EstimateByPlaneSweepWindows(reference, sources, range.min, range.max, candidates.front(),
                                                   {radius}, max_image_size)
                           .front());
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
  const std::string unrefined_path = workspace.DepthMapPath(view.name, kUnrefinedMapKind);
  std::optional<MatFile> unrefined;
  if (refine && options.refinement.Enabled()) {
    if (options.keep_unrefined) unrefined = depth;
    const auto start = std::chrono::steady_clock::now();
    cv::Mat map(depth.height(), depth.width(), CV_32F, depth.data().data());
    const PhotometricRefinementResult refined =
        RefineDepthMapPhotometrically(reference, sources, map, options.refinement);
    refined.depth.copyTo(map);  // map shares depth's pixels
    if (unrefined) {            // a dropped depth must not come back as the filter's other candidate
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
  const PinholeCamera camera = view.ScaledTo(depth.width(), depth.height());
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
    // A sweep at a smaller working size is upsampled as the network's maps are; one larger than the maps (the
    // network's maps at half size) is decimated.
    if (sweep_depth.width() < depth.width()) {
      sweep_depth = UpsampleDepthMap(sweep_depth, depth.width(), depth.height());
    } else if (sweep_depth.width() > depth.width() || sweep_depth.height() != depth.height()) {
      sweep_depth = ResizeNearest(sweep_depth, depth.width(), depth.height());
    }
    WriteMatFile(workspace.DepthMapPath(view.name, SweepMapKind(first_sweep + k)), sweep_depth);
  }
  // Stale ones of an earlier run with other sweeps would become the filter's candidates.
  for (size_t k = 0; k < first_sweep; ++k) fs::remove(workspace.DepthMapPath(view.name, SweepMapKind(k)));
  for (size_t k = first_sweep + sweeps.size(); fs::exists(workspace.DepthMapPath(view.name, SweepMapKind(k))); ++k) {
    fs::remove(workspace.DepthMapPath(view.name, SweepMapKind(k)));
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

std::string FailureRecordPath(const Workspace& workspace, const std::string& name) {
  return (fs::path(workspace.StereoPath()) / "failed" / (name + ".txt")).string();
}

void RecordFailure(const Workspace& workspace, const std::string& name, const std::string& reason) {
  const fs::path path = FailureRecordPath(workspace, name);
  fs::create_directories(path.parent_path());
  WriteFileAtomically(path.string(), reason + "\n");
}

std::string RecordedFailure(const Workspace& workspace, const std::string& name) {
  const std::string path = FailureRecordPath(workspace, name);
  if (!fs::is_regular_file(path)) return "";
  std::string reason = ReadFileContents(path);
  while (!reason.empty() && (reason.back() == '\n' || reason.back() == '\r')) reason.pop_back();
  return reason.empty() ? "failed in an earlier run" : reason;
}

}  // namespace mvs
