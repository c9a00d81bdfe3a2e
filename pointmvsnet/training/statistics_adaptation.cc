// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/statistics_adaptation.h"

#include "colmap_plugin/formats/file_lock.h"
#include "pointmvsnet/synthetic/random.h"
#include "pointmvsnet/training/sample_scaling.h"
#include "pointmvsnet/training/trainer.h"
#include "pointmvsnet/weights_file_format.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace mvs {
namespace {

namespace fs = std::filesystem;

std::string Hex(uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(value));
  return text;
}

// What decides the adapted statistics, as the metadata written with them: equal records, equal files.
std::map<std::string, std::string> Record(const StatisticsAdaptationOptions& o, const std::string& base_bytes,
                                          const WorkspaceSamples& samples, const std::vector<size_t>& views) {
  std::ostringstream names, schedule;
  for (const size_t i : views) {
    const StereoViewPlan& plan = samples.plan(i);
    names << samples.name(i) << ":" << plan.range.min << "-" << plan.range.max;
    for (const ScoredView& source : plan.sources) names << "," << source.name;
    names << ";";
  }
  schedule << "D=" << o.num_depth_planes << " iterations=" << o.num_iterations << " steps=";
  for (const double step : o.flow_step_fractions) schedule << step << ",";
  schedule << " max_image_size=" << o.max_image_size;
  // Only where it reduces, so that files adapted before it existed stay valid.
  if (o.working.MayReduce()) {
    schedule << " working=" << o.working.scale << "," << o.working.max_image_size << "," << o.working.min_image_size;
  }
  schedule << " coarse_max_image_size=" << o.coarse_max_image_size << " chunk_points=" << o.chunk_points
           << " crop_share=" << o.crop_share << " modules=";
  for (const std::string& module : o.modules) schedule << module << ",";
  return {{"adapted_base_weights", Hex(StableHash(base_bytes))},
          {"adapted_views", std::to_string(views.size()) + " views, plans " + Hex(StableHash(names.str()))},
          {"adapted_schedule", schedule.str()}};
}

// "" when the file at `path` reads back and carries `record`, else what differs.
std::string Mismatch(const std::string& path, const std::map<std::string, std::string>& record) {
  if (!fs::exists(path)) return "none yet";
  try {
    const WeightsFileRecords file = ParseWeightsFile(ReadFileContents(path), path);
    for (const auto& [key, value] : record) {
      const auto found = file.metadata.find(key);
      if (found == file.metadata.end()) return path + " has no " + key;
      if (found->second != value) {
        return key == "adapted_base_weights" ? "the base weights changed"
               : key == "adapted_views"      ? "the workspace's views, sources or depth ranges changed"
                                             : "the schedule changed (" + found->second + " -> " + value + ")";
      }
    }
  } catch (const std::exception& error) {
    return error.what();
  }
  return "";
}

// Crop k of the reference (sides crop_share of the image's, multiples of 8): the centre, then towards the corners.
void CropReference(TrainingSample* sample, double crop_share, size_t k) {
  cv::Mat& image = sample->reference.image;
  const int w = std::max(64, static_cast<int>(std::lround(image.cols * crop_share / 8)) * 8);
  const int h = std::max(64, static_cast<int>(std::lround(image.rows * crop_share / 8)) * 8);
  if (w >= image.cols && h >= image.rows) return;
  // Fractions of the free margin: centre, top left, bottom right, top right, bottom left (a quarter in from each edge).
  static const double kPlaces[5][2] = {{0.5, 0.5}, {0.25, 0.25}, {0.75, 0.75}, {0.75, 0.25}, {0.25, 0.75}};
  const double* place = kPlaces[k % 5];
  const int x0 = static_cast<int>(std::lround(place[0] * std::max(0, image.cols - w)));
  const int y0 = static_cast<int>(std::lround(place[1] * std::max(0, image.rows - h)));
  image = image(cv::Rect(x0, y0, std::min(w, image.cols), std::min(h, image.rows))).clone();
  sample->reference.K(0, 2) -= x0;  // an integer shift of the pixel grid, exact in any pixel convention
  sample->reference.K(1, 2) -= y0;
}

}  // namespace

void StatisticsAdaptationOptions::Check() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(!base_weights_path.empty(), "statistics adaptation: no base weights file");
  require(num_depth_planes >= 8 && num_depth_planes % 8 == 0, "--PointMVSNet.num_depth_planes must be a multiple of 8");
  require(num_iterations >= 0 && num_iterations <= 4, "--PointMVSNet.num_iterations must be 0..4");
  require(max_views >= 1, "--PointMVSNet.adapt_max_views must be >= 1");
  require(crop_share >= 0.1 && crop_share <= 1, "--PointMVSNet.adapt_crop_share must be in [0.1, 1]");
  require(chunk_points == 0 || chunk_points >= 1000,
          "statistics adaptation: chunk_points must be 0 (one tile) or >= 1000");
  require(num_threads >= 0, "statistics adaptation: num_threads must be >= 0");
  samples.Check();
}

std::string AdaptedWeightsPath(const std::string& workspace_path) {
  return (fs::path(workspace_path) / "stereo" / "point_mvsnet.adapted.weights").string();
}

StatisticsAdaptationResult AdaptStatisticsToWorkspace(const std::string& workspace_path,
                                                      const StatisticsAdaptationOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  StatisticsAdaptationResult result;
  result.weights_path = AdaptedWeightsPath(workspace_path);
  WorkspaceSampleOptions sample_options = options.samples;
  sample_options.labels = WorkspaceLabels::kNone;
  const WorkspaceSamples samples(workspace_path, sample_options);
  const std::vector<size_t> views = samples.Spread(options.max_views);
  const std::string base_bytes = ReadFileContents(options.base_weights_path);
  const WeightsFileRecords base = ParseWeightsFile(base_bytes, options.base_weights_path);
  if (base.kind != "weights")
    throw std::runtime_error(options.base_weights_path + ": not a weights file (kind=" + base.kind + ")");
  const std::map<std::string, std::string> record = Record(options, base_bytes, samples, views);

  // Shards wait here while one of them adapts; they then find its file and reuse it.
  const FileLock lock = FileLock::Acquire((fs::path(workspace_path) / "stereo" / "locks" / "adaptation.lock").string());
  result.why_computed = Mismatch(result.weights_path, record);
  result.num_views = views.size();
  if (result.why_computed.empty()) {
    result.reused = true;
    std::printf("Batch-norm statistics of %s adapted to %zu views are up to date: %s\n",
                options.base_weights_path.c_str(), views.size(), result.weights_path.c_str());
    std::fflush(stdout);
    return result;
  }

  TrainerOptions trainer_options;
  NetworkConfig network;
  network.num_depth_planes = options.num_depth_planes;
  network.UseTestSchedule(options.num_iterations);
  if (!options.flow_step_fractions.empty()) network.flow_step_fractions = options.flow_step_fractions;
  network.UseArchitectureOf(base.config);
  network.drop_worst_sources = base.config.drop_worst_sources;
  trainer_options.network = network;
  trainer_options.max_image_size = -1;  // the views are scaled here, before the crop
  trainer_options.statistics_chunk_points = options.chunk_points;
  trainer_options.statistics_coarse_max_image_size = options.coarse_max_image_size;
  trainer_options.statistics_modules = options.modules;
  trainer_options.num_threads = options.num_threads;
  trainer_options.device = options.device;
  Trainer trainer(trainer_options);
  trainer.LoadWeights(options.base_weights_path);
  if (base.config.normalization != Normalization::kBatchNorm) {
    throw std::runtime_error(options.base_weights_path + ": the network has no batch norm to adapt (group norm)");
  }
  std::printf("Adapting the batch-norm statistics of %s to %zu of %zu views (%s; no labels, parameters unchanged)\n",
              options.base_weights_path.c_str(), views.size(), samples.size(), result.why_computed.c_str());
  std::fflush(stdout);
  for (size_t k = 0; k < views.size(); ++k) {
    const auto view_start = std::chrono::steady_clock::now();
    TrainingSample sample;
    try {
      sample = samples.Load(views[k]);
    } catch (const std::runtime_error& error) {
      // An unreadable image fails the views that need it, later, each with its reason; the statistics come from
      // the others (a deterministic choice, so shards still agree on the file).
      std::printf("  Adaptation view %zu / %zu (%s): left out: %s\n", k + 1, views.size(),
                  samples.name(views[k]).c_str(), error.what());
      std::fflush(stdout);
      continue;
    }
    ScaleSampleToNetworkSize(&sample,
                             options.working.StageMaxImageSize(sample.reference.image.cols, sample.reference.image.rows,
                                                               options.max_image_size));
    const int coarse_downscale = CoarseDownscale(sample.reference.image.size(), options.coarse_max_image_size);
    CropReference(&sample, options.crop_share, k);
    trainer.UpdateStatistics({sample}, coarse_downscale);
    std::printf("  Adaptation view %zu / %zu (%s): %.2f s\n", k + 1, views.size(), samples.name(views[k]).c_str(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - view_start).count());
    std::fflush(stdout);
  }
  std::map<std::string, std::string> metadata = record;
  metadata["adapted_from"] = fs::path(options.base_weights_path).filename().string();
  trainer.SaveWeights(result.weights_path, metadata);  // atomically: a killed run leaves no partial file
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("Adapted weights: %s (%.1f s)\n", result.weights_path.c_str(), result.seconds);
  std::fflush(stdout);
  return result;
}

}  // namespace mvs
