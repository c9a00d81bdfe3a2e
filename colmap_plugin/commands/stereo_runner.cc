#include "colmap_plugin/commands/stereo_runner.h"

#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/plane_sweep_estimate.h"

#include "colmap_plugin/mat_file.h"
#include "colmap_plugin/workspace.h"
#include "fusion_bridge/colmap_fusion.h"
#include "fusion_bridge/map_camera.h"
#include "fusion_bridge/normals.h"
#include "fusion_bridge/photometric_filter.h"
#include "view_selection/view_score.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mvs {
namespace {

namespace fs = std::filesystem;

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string DefaultWeightsPath() { return MVS_DEFAULT_WEIGHTS_PATH; }

// The patch-match.cfg entries this run takes: names, then index range, then shard.
std::vector<PatchMatchEntry> SelectEntries(const std::vector<PatchMatchEntry>& all, const StereoOptions& options,
                                           const Workspace& workspace) {
  std::vector<PatchMatchEntry> entries;
  if (!options.image_names.empty()) {
    std::set<std::string> wanted(options.image_names.begin(), options.image_names.end());
    for (const auto& name : wanted) {
      if (!workspace.HasView(name)) {
        throw std::runtime_error("--image_names: no image named '" + name + "' in " + workspace.path());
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
  return sharded;
}

InputView LoadInputView(const View& view) {
  InputView input;
  input.image = cv::imread(view.image_path, cv::IMREAD_COLOR);
  if (input.image.empty()) throw std::runtime_error(view.image_path + ": cannot read the image");
  if (input.image.cols != view.width || input.image.rows != view.height) {
    throw std::runtime_error(view.image_path + ": image is " + std::to_string(input.image.cols) + "x" +
                             std::to_string(input.image.rows) + " but its camera is " + std::to_string(view.width) +
                             "x" + std::to_string(view.height));
  }
  input.K = view.K;
  input.R = view.R;
  input.t = view.t;
  return input;
}

bool OutputsExist(const Workspace& workspace, const std::string& name) {
  return fs::exists(workspace.DepthMapPath(name, "photometric")) &&
         fs::exists(workspace.NormalMapPath(name, "photometric")) && fs::exists(workspace.ConfidenceMapPath(name));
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
  estimator.use_cuda = options.device != "cpu";
  estimator.foveation = options.foveated ? FoveationMode::kAuto : FoveationMode::kNone;
  estimator.Check();
  return estimator;
}

struct WrittenMaps {
  size_t num_valid = 0;
  int width = 0, height = 0;
};

// Confidence and normals first, depth last: a view counts as done only once its depth map exists, and
// every file is renamed into place whole.
WrittenMaps WriteViewMaps(const Workspace& workspace, const View& view, const DepthEstimate& estimate,
                          const StereoOptions& options) {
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
  if (options.filter) {
    PhotometricFilterOptions photometric;
    photometric.min_confidence = options.min_confidence;
    ApplyPhotometricFilter(confidence, photometric, &depth, workspace.ConfidenceMapPath(view.name));
  }
  const MapCamera camera = MapCamera::FromView(view, depth.width(), depth.height());
  MatFile normals = ComputeNormalMap(depth, camera.K, options.geometric.normals);
  WrittenMaps written;
  written.width = depth.width();
  written.height = depth.height();
  for (float d : depth.data()) written.num_valid += d > 0;
  WriteMatFile(workspace.ConfidenceMapPath(view.name), confidence);
  WriteMatFile(workspace.NormalMapPath(view.name, "photometric"), normals);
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
  require(method == "point_mvsnet" || method == "plane_sweep",
          "--PatchMatchStereo.method must be point_mvsnet or plane_sweep, got '" + method + "'");
  require(plane_sweep_window_radius >= 1, "--PlaneSweep.window_radius must be >= 1");
  require(workspace_format == "COLMAP", "--workspace_format: only COLMAP is supported, got '" + workspace_format + "'");
  CheckImageSizeLimit(max_image_size, "patch_match_stereo", "--PointMVSNet.max_image_size");
  CheckImageSizeLimit(coarse_max_image_size, "patch_match_stereo", "--PointMVSNet.coarse_max_image_size");
  require(num_source_views >= 1, "--PointMVSNet.num_source_views must be >= 1");
  require(num_depth_planes >= 8 && num_depth_planes % 8 == 0, "--PointMVSNet.num_depth_planes must be a multiple of 8");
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
  require(first_view >= 0, "--first_view must be >= 0");
  require(last_view == -1 || last_view >= first_view, "--last_view must be -1 or >= --first_view");
  require(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count, "--shard: need 0 <= i < n");
  depth_range.Check();
  PhotometricFilterOptions photometric;
  photometric.min_confidence = min_confidence;
  photometric.Check();
  geometric.Check();
}

std::vector<double> StereoOptions::FlowStepFractions() const {
  return ParseNumberList(flow_step_fractions, "patch_match_stereo", "--PointMVSNet.flow_step_fractions");
}

size_t StereoReport::Count(StereoViewReport::Status status) const {
  size_t count = 0;
  for (const auto& view : views) count += view.status == status;
  return count;
}

StereoReport RunStereo(const StereoOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const Workspace workspace(options.workspace_path);
  if (!fs::is_directory(workspace.StereoPath())) {
    throw std::runtime_error(workspace.StereoPath() + ": missing stereo/ folder; is this a dense workspace "
                             "written by `colmap image_undistorter --output_type COLMAP`?");
  }
  // Fail before any network work when the outputs cannot be written.
  for (const char* folder : {"depth_maps", "normal_maps", "confidence_maps"}) {
    const fs::path path = fs::path(workspace.StereoPath()) / folder;
    std::error_code error;
    fs::create_directories(path, error);
    if (error || !fs::is_directory(path)) {
      throw std::runtime_error(path.string() + ": cannot create the output folder (" +
                               (error ? error.message() : std::string("a file is in the way")) + ")");
    }
  }
  const std::vector<PatchMatchEntry> all_entries = workspace.ReadPatchMatchEntries();
  const std::vector<PatchMatchEntry> entries = SelectEntries(all_entries, options, workspace);

  // The network is loaded once, before the first view, unless every view is done already; a bad weights
  // file is a problem of the whole run, not of one view.
  std::function<DepthEstimate(const InputView&, const std::vector<InputView>&, double, double)> estimate_depth;
  std::unique_ptr<DepthEstimator> estimator;
  const bool needs_estimator = std::any_of(entries.begin(), entries.end(), [&](const PatchMatchEntry& entry) {
    return options.overwrite || !OutputsExist(workspace, entry.reference);
  });
  if (needs_estimator && options.method == "plane_sweep") {
    PlaneSweepOptions sweep;
    sweep.num_planes = options.num_depth_planes;
    sweep.window_radius = options.plane_sweep_window_radius;
    sweep.Check();
    std::cout << "Method: plane-sweep NCC stereo (" << sweep.num_planes << " planes, " << 2 * sweep.window_radius + 1
              << "x" << 2 * sweep.window_radius + 1 << " windows)" << std::endl;
    estimate_depth = [sweep, max_image_size = options.max_image_size](const InputView& reference,
                                                                      const std::vector<InputView>& sources,
                                                                      double depth_min, double depth_max) {
      return EstimateByPlaneSweep(reference, sources, depth_min, depth_max, sweep, max_image_size);
    };
  } else if (needs_estimator) {
    const std::string weights_path = options.weights_path.empty() ? DefaultWeightsPath() : options.weights_path;
    if (!fs::exists(weights_path)) {
      throw std::runtime_error(weights_path + ": weights file not found (train with `colmap_pointmvsnet train` "
                               "or pass --PointMVSNet.weights_path)");
    }
    estimator = DepthEstimator::Create(EstimatorOptions(options), weights_path);
    std::cout << "Network: " << weights_path << " (" << estimator->NumParameters() << " parameters) on "
              << estimator->DeviceName() << std::endl;
    estimate_depth = [&estimator](const InputView& reference, const std::vector<InputView>& sources, double depth_min,
                                  double depth_max) { return estimator->Estimate(reference, sources, depth_min, depth_max); };
  }

  StereoReport report;
  for (size_t i = 0; i < entries.size(); ++i) {
    const PatchMatchEntry& entry = entries[i];
    const View& view = workspace.view(workspace.ViewIndex(entry.reference));
    std::cout << "\nProcessing view " << i + 1 << " / " << entries.size() << " for " << view.name << std::endl;
    StereoViewReport view_report;
    view_report.name = view.name;
    const auto view_start = std::chrono::steady_clock::now();
    if (!options.overwrite && OutputsExist(workspace, view.name)) {
      view_report.status = StereoViewReport::Status::kSkipped;
      view_report.message = "maps exist";
      std::cout << "  Skipped: its maps exist (--overwrite 1 recomputes them)" << std::endl;
      report.views.push_back(view_report);
      continue;
    }
    try {
      SourceViewSelection selection = SelectSourceViews(workspace, entry);
      if (selection.sources.empty()) {
        throw std::runtime_error("no source views (it shares no sparse points with any other view)");
      }
      if (static_cast<int>(selection.sources.size()) > options.num_source_views) {
        selection.sources.resize(options.num_source_views);
      }
      const DepthRange range = ComputeDepthRange(view, workspace.model(), options.depth_range);
      std::cout << "  Sources: " << JoinNames(selection.sources) << "\n  Depth range: [" << range.min << ", "
                << range.max << "]";
      if (range.num_points > 0) std::cout << " from " << range.num_points << " sparse points";
      std::cout << std::endl;

      const InputView reference = LoadInputView(view);
      std::vector<InputView> sources;
      for (const auto& source : selection.sources) sources.push_back(LoadInputView(workspace.view(source.view_index)));
      const DepthEstimate estimate = estimate_depth(reference, sources, range.min, range.max);
      for (const auto& stage : estimate.stages) {
        std::cout << "  " << std::left << std::setw(12) << stage.name << std::right << std::fixed
                  << std::setprecision(3) << stage.seconds << " s" << std::defaultfloat;
        if (stage.points_full > 0 && stage.points_processed < stage.points_full) {
          std::cout << "  (" << stage.points_processed << " of " << stage.points_full << " points)";
        }
        std::cout << "\n";
      }
      const WrittenMaps written = WriteViewMaps(workspace, view, estimate, options);
      view_report.num_valid = written.num_valid;
      std::cout << "  Wrote " << written.width << "x" << written.height << " maps, " << std::fixed
                << std::setprecision(1) << 100.0 * written.num_valid / (written.width * written.height)
                << "% valid" << std::defaultfloat << std::endl;
    } catch (const std::exception& error) {
      view_report.status = StereoViewReport::Status::kFailed;
      view_report.message = error.what();
      std::cout << "  FAILED: " << error.what() << std::endl;
    }
    view_report.seconds = SecondsSince(view_start);
    std::cout << "  Elapsed time: " << std::fixed << std::setprecision(3) << SecondsSince(start) / 60.0
              << " [minutes]" << std::defaultfloat << std::endl;
    report.views.push_back(view_report);
  }

  if (options.geom_consistency) {
    // The filter compares each view with its sources: with shards, wait until every view has its maps,
    // so that the result does not depend on which shard finished first.
    std::vector<std::string> missing;
    for (const auto& entry : all_entries) {
      if (!fs::exists(workspace.DepthMapPath(entry.reference, "photometric"))) missing.push_back(entry.reference);
    }
    std::vector<std::string> names;
    for (const auto& view : report.views) {
      if (view.status != StereoViewReport::Status::kFailed) names.push_back(view.name);
    }
    if (!missing.empty() && report.Count(StereoViewReport::Status::kFailed) < missing.size()) {
      report.geometric_filter_note = std::to_string(missing.size()) +
                                     " views have no photometric maps yet (other shards?): run `colmap_pointmvsnet "
                                     "geometric_filter --workspace_path " + options.workspace_path +
                                     "` when all are done";
    } else if (!names.empty()) {
      std::cout << "\nGeometric consistency filter" << std::endl;
      GeometricFilterOptions geometric = options.geometric;
      geometric.image_names = names;
      geometric.input_type = "photometric";
      geometric.output_type = "geometric";
      geometric.use_photometric_filter = false;  // the photometric maps were filtered when written
      GeometricFilter(workspace, geometric);
      report.geometric_filter_ran = true;
    }
  }
  // fusion.cfg lists the views with maps, so `colmap stereo_fusion` works right after this command.
  if (report.geometric_filter_ran) {
    WriteWorkspaceFusionConfig(workspace, "geometric");
  } else if (report.Count(StereoViewReport::Status::kFailed) < report.views.size()) {
    try {
      WriteWorkspaceFusionConfig(workspace, "photometric");
    } catch (const std::exception&) {
      // No view has maps yet: nothing to fuse, nothing to list.
    }
  }
  report.seconds = SecondsSince(start);
  return report;
}

void PrintStereoReport(const StereoReport& report) {
  std::cout << "\nSummary: " << report.Count(StereoViewReport::Status::kDone) << " views done, "
            << report.Count(StereoViewReport::Status::kSkipped) << " skipped (maps existed), "
            << report.Count(StereoViewReport::Status::kFailed) << " failed" << std::endl;
  for (const auto& view : report.views) {
    if (view.status == StereoViewReport::Status::kFailed) {
      std::cout << "  failed: " << view.name << ": " << view.message << std::endl;
    }
  }
  if (!report.geometric_filter_note.empty()) std::cout << "Geometric filter deferred: " << report.geometric_filter_note << std::endl;
  std::cout << "Elapsed time: " << std::fixed << std::setprecision(3) << report.seconds / 60.0 << " [minutes]"
            << std::defaultfloat << std::endl;
}

}  // namespace mvs
