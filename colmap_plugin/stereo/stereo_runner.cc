// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/stereo_runner.h"

#include "pointmvsnet/methods/plane_sweep_method.h"
#include "pointmvsnet/methods/point_mvsnet_method.h"

#include "colmap_plugin/formats/file_digest.h"
#include "colmap_plugin/formats/file_lock.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/option_values.h"
#include "colmap_plugin/formats/workspace.h"
#include "colmap_plugin/stereo/shipped_files.h"
#include "colmap_plugin/stereo/stereo_finish.h"
#include "colmap_plugin/stereo/stereo_map_record.h"
#include "colmap_plugin/stereo/stereo_memory.h"
#include "colmap_plugin/stereo/stereo_view_maps.h"
#include "fusion_bridge/colmap_fusion.h"
#include "fusion_bridge/depth_sampling.h"
#include "fusion_bridge/normals.h"
#include "fusion_bridge/photometric_filter.h"
#include "pointmvsnet/methods/depth_method.h"
#include "pointmvsnet/training/statistics_adaptation.h"
#include "view_selection/stereo_view_plan.h"
#include "view_selection/view_score.h"

#include <opencv2/imgcodecs.hpp>

#include <unistd.h>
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

namespace mvs {
namespace {

namespace fs = std::filesystem;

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
    why << workspace.PatchMatchConfigPath() << ": the options select no views (" << entries.size() << " entries";
    if (!options.image_names.empty()) why << " named by --image_names";
    why << ", --first_view " << options.first_view << ", --last_view " << options.last_view << ", --shard "
        << options.shard_index << "/" << options.shard_count << ")";
    throw std::runtime_error(why.str());
  }
  return sharded;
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
        throw std::runtime_error(path.string() +
                                 ": the output folder is not writable (read-only, full, or "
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
  estimator.working = options.network_working;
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

PointMVSNetMethodOptions NetworkMethodOptions(const StereoOptions& options) {
  return {EstimatorOptions(options), options.weights_path.empty() ? ShippedWeightsPath() : options.weights_path};
}

// The plane sweep's options: the plane_sweep method's, and those the sweep candidates start from.
PlaneSweepOptions SweepOptions(const StereoOptions& options) {
  PlaneSweepOptions sweep = options.PlaneSweep().sweep;
  sweep.num_planes = options.SweepNumPlanes();
  return sweep;
}

// Every method's options group: those the methods declare themselves, the network's and the plane sweep's (a method
// reads its own).
DepthMethodOptions MethodOptions(const StereoOptions& options) {
  DepthMethodOptions method = options.method_options;
  method.Set(NetworkMethodOptions(options));
  PlaneSweepMethodOptions sweep = options.PlaneSweep();
  sweep.sweep = SweepOptions(options);
  sweep.max_image_size = options.max_image_size;
  method.Set(sweep);
  return method;
}

StatisticsAdaptationOptions AdaptationOptions(const StereoOptions& options, const std::string& base_weights_path) {
  StatisticsAdaptationOptions adaptation;
  adaptation.base_weights_path = base_weights_path;
  adaptation.num_depth_planes = options.num_depth_planes;
  adaptation.num_iterations = options.num_iterations;
  if (!options.flow_step_fractions.empty()) adaptation.flow_step_fractions = options.FlowStepFractions();
  adaptation.max_image_size = options.max_image_size;
  adaptation.working = options.network_working;  // the images as inference sees them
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

std::string JoinNames(const std::vector<ScoredView>& views) {
  std::ostringstream out;
  for (size_t i = 0; i < views.size(); ++i) out << (i ? ", " : "") << views[i].name;
  return out.str();
}

}  // namespace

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

}  // namespace

StereoReport RunStereo(const StereoOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  // Images are checked below for the views this run needs: a missing image elsewhere is no reason to stop.
  const Workspace workspace(options.workspace_path, /*check_images=*/false);
  if (!fs::is_directory(workspace.StereoPath())) {
    throw std::runtime_error(workspace.StereoPath() +
                             ": missing stereo/ folder; is this a dense workspace "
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
    wanted_records.emplace(entry.reference,
                           ViewMapRecord(workspace, plans.at(entry.reference), options, weights_sha256));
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
  if (DepthMethodTraitsOf(options.method).learned) {
    const int num_cuda = DepthEstimator::NumCudaDevices();
    if (options.device == "cuda" && num_cuda == 0) {
      throw std::runtime_error(
          "--PointMVSNet.device cuda: there is no CUDA device here (this build's LibTorch "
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
  // The sweeps' options (SweepMapKind's order). With method plane_sweep and further windows, the first is the
  // method's own sweep: all are computed in one pass, the first becomes the view's map, the others its candidates.
  std::vector<PlaneSweepOptions> sweep_candidate_options;
  const bool sweep_is_method = DepthMethodTraitsOf(options.method).sweeps_planes;
  if (needs_method) {
    DepthMethodOptions method_options = MethodOptions(options);
    method = CreateDepthMethod(options.method, method_options);  // the base weights checked, with its messages
    if (options.adapt_statistics && DepthMethodTraitsOf(options.method).learned) {
      PointMVSNetMethodOptions network = method_options.Get<PointMVSNetMethodOptions>();
      network.weights_path =
          AdaptStatisticsToWorkspace(options.workspace_path, AdaptationOptions(options, network.weights_path))
              .weights_path;
      method_options.Set(network);
      method = CreateDepthMethod(options.method, method_options);
    }
    std::cout << method->Description() << std::endl;
    const std::vector<double>& extra_shares =
        sweep_is_method ? options.PlaneSweep().extra_window_shares : options.extra_sweep_window_shares;
    if (options.NumSweepMapKinds() > 0) {
      PlaneSweepOptions sweep = SweepOptions(options);
      if (!sweep_is_method) sweep.num_planes = options.CandidateSweepNumPlanes();
      sweep_candidate_options.push_back(sweep);
      for (const double share : extra_shares) {
        sweep.window_radius = -1;
        sweep.window_share = share;
        sweep_candidate_options.push_back(sweep);
      }
      for (size_t k = sweep_is_method ? 1 : 0; k < sweep_candidate_options.size(); ++k) {
        std::cout << "Further candidate " << SweepMapKind(k) << ": "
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
    const std::string problem = options.overwrite
                                    ? map_problems.at(view.name)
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
                  << plan.range.view_points_max << "): check --PatchMatchStereo.depth_min / depth_max against the scene"
                  << std::endl;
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
      const WrittenMaps written = WriteViewMaps(workspace, view, estimate, options, method->RefinedPhotometrically(),
                                                reference, sources, sweeps, first_sweep, wanted_records.at(view.name));
      if (written.refinement_seconds > 0) {
        std::cout << "  " << std::left << std::setw(15) << "refinement" << std::right << std::fixed
                  << std::setprecision(3) << written.refinement_seconds << " s  (" << std::setprecision(1)
                  << 100 * written.refined_fraction << "% of the depths moved)" << std::defaultfloat << "\n";
      }
      view_report.num_valid = written.num_valid;
      std::cout << "  Wrote " << written.width << "x" << written.height << " maps, " << std::fixed
                << std::setprecision(1) << 100.0 * written.num_valid / (written.width * written.height) << "% valid"
                << std::defaultfloat << std::endl;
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
    std::cout << "  Elapsed time: " << std::fixed << std::setprecision(3) << SecondsSince(start) / 60.0 << " [minutes]"
              << std::defaultfloat << std::endl;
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
    std::cout << "fusion.cfg lists " << report.fused_views.size() << " views (" << report.fusion_input_type << " maps)"
              << std::endl;
  }
  std::cout << "Elapsed time: " << std::fixed << std::setprecision(3) << report.seconds / 60.0 << " [minutes]"
            << std::defaultfloat << std::endl;
}

}  // namespace mvs
