// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/network_evaluation.h"

#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/option_values.h"
#include "colmap_plugin/formats/workspace.h"
#include "evaluation/covisibility.h"
#include "evaluation/miss_budget.h"
#include "fusion_bridge/depth_sampling.h"
#include "fusion_bridge/photometric_filter.h"
#include "pointmvsnet/methods/photometric_refinement.h"
#include "pointmvsnet/methods/plane_sweep_method.h"
#include "pointmvsnet/training/depth_accuracy.h"
#include "pointmvsnet/training/evaluation_pictures.h"
#include "pointmvsnet/training/real_scenes.h"
#include "pointmvsnet/training/tum_source_registration.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace mvs {

void EvaluateNetworkOptions::Check() const {
  refinement.Check("evaluate_network: --Refinement.");
  for (const std::string& variant : refinement_variants)
    refinement.WithOverrides(variant).Check("evaluate_network: --Evaluate.refinement_variants " + variant + ": ");
  if (tum_multiview_views < -1 || tum_multiview_sources < 1)
    throw std::invalid_argument(
        "evaluate_network: --Evaluate.tum_multiview_views must be >= -1 and "
        "--Evaluate.tum_multiview_sources >= 1");
  if (num_samples < 0 || tum_pairs < 0) throw std::invalid_argument("evaluate_network: sample counts must be >= 0");
  if (image_width % 8 || image_height % 8 || image_width < 64 || image_height < 64)
    throw std::invalid_argument("evaluate_network: image sizes must be multiples of 8, >= 64");
  CheckImageSizeLimit(coarse_max_image_size, "evaluate_network", "--Evaluate.coarse_max_image_size");
  CheckDropWorstSources(drop_worst_sources, "evaluate_network", "--Evaluate.drop_worst_sources");
  if (num_views < 2) throw std::invalid_argument("evaluate_network: --Evaluate.num_views must be >= 2");
  if (split != "test" && split != "validation")
    throw std::invalid_argument("evaluate_network: --Evaluate.split must be test or validation");
  if (!std::filesystem::exists(weights_path)) throw std::runtime_error(weights_path + ": no such weights file");
}

NetworkConfig EvaluateNetworkOptions::Schedule() const {
  NetworkConfig schedule;
  schedule.num_depth_planes = num_depth_planes;
  try {
    schedule.depth_spacing = DepthSpacingFromName(depth_spacing);
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(std::string("evaluate_network: --Evaluate.depth_spacing: ") + error.what());
  }
  schedule.flow_scales = ParseNumberList(flow_scales, "evaluate_network", "--Evaluate.flow_scales");
  schedule.flow_step_fractions =
      ParseNumberList(flow_step_fractions, "evaluate_network", "--Evaluate.flow_step_fractions");
  schedule.Check();
  return schedule;
}

std::vector<float> ResampleNearest(const std::vector<float>& map, int w, int h, int width, int height) {
  std::vector<float> out(static_cast<size_t>(width) * height);
  ResampleNearest(map.data(), w, h, out.data(), width, height);
  return out;
}

namespace {

struct EvalView {
  std::string name;
  InputView reference;
  std::vector<InputView> sources;
  double depth_min = 0, depth_max = 0;
  cv::Mat ground_truth;  // CV_32F at the reference image size
  // The ground truth where at least one source sees the surface (0 elsewhere): what stereo can measure.
  cv::Mat seen_ground_truth;
  // The ground truth where every source sees the surface: no occlusion for the cost to tolerate.
  cv::Mat all_seen_ground_truth;
  cv::Mat sources_seeing;  // CV_8U: 0 no source sees the pixel's surface, 128 some do, 255 all do
  double seen_share = 0;   // of the ground-truth pixels
};

// "Within" thresholds of the tables (|d - d_gt| / d_gt). The TUM ground truth registers the images only to a few
// pixels (docs/training.md, "TUM ground truth"), which is several per cent of depth at their disparities: its
// table adds the coarser thresholds the two-view literature reports on it.
const std::vector<double> kSyntheticThresholds = {0.005, 0.01, 0.02};
const std::vector<double> kTumThresholds = {0.01, 0.02, 0.05, 0.1, 0.25};

// Pixel counts of the seen-pixel tables.
struct SeenCounts {
  size_t valid = 0, seen_by_some = 0, seen_by_all = 0;
};

// Sets view->seen_ground_truth and all_seen_ground_truth (the ground truth that some / every source sees,
// evaluation/covisibility.h), view->sources_seeing and view->seen_share, and adds the pixel counts to *counts.
void AddSeenGroundTruth(EvalView* view, const std::vector<cv::Mat>& source_depths, double tolerance,
                        SeenCounts* counts) {
  const DepthView reference = ToDepthView(view->reference, view->ground_truth);
  const cv::Size size = view->ground_truth.size();
  cv::Mat some(size, CV_8UC1, cv::Scalar(0)), all(size, CV_8UC1, cv::Scalar(1));
  for (size_t i = 0; i < view->sources.size(); ++i) {
    const cv::Mat mask = SeenBySources(reference, {ToDepthView(view->sources[i], source_depths[i])}, tolerance);
    some |= mask;
    all &= mask;
  }
  view->seen_ground_truth = MaskedDepth(view->ground_truth, some);
  view->all_seen_ground_truth = MaskedDepth(view->ground_truth, all);
  view->sources_seeing = cv::Mat(some.size(), CV_8UC1, cv::Scalar(0));
  view->sources_seeing.setTo(128, some);
  view->sources_seeing.setTo(255, all);
  const int num_seen = cv::countNonZero(some), num_valid = cv::countNonZero(view->ground_truth > 0);
  view->seen_share = num_valid ? static_cast<double>(num_seen) / num_valid : 0.0;
  counts->seen_by_some += num_seen;
  counts->seen_by_all += cv::countNonZero(view->all_seen_ground_truth > 0);
  counts->valid += num_valid;
}

using PixelSet = EvaluatedPixels;
constexpr PixelSet kPixelSets[] = {PixelSet::kValid, PixelSet::kSeenBySome, PixelSet::kSeenByAll};
static_assert(std::size(kPixelSets) == kNumEvaluatedPixelSets);

const cv::Mat& GroundTruth(const EvalView& view, PixelSet pixels) {
  return pixels == PixelSet::kValid        ? view.ground_truth
         : pixels == PixelSet::kSeenBySome ? view.seen_ground_truth
                                           : view.all_seen_ground_truth;
}

// A row while the views are scored: its meters pool the pixels of every view.
struct Method {
  std::string name;
  std::array<DepthAccuracyMeter, std::size(kPixelSets)> meters;  // indexed by PixelSet
  double seconds = 0;
  int views = 0;
  int width = 0, height = 0;

  // Scores a w x h map of `view` against the ground truth of every pixel set.
  void Add(int w, int h, const std::vector<float>& depth, const EvalView& view) {
    for (const PixelSet pixels : kPixelSets)
      meters[static_cast<size_t>(pixels)].Add(w, h, depth, GroundTruth(view, pixels), view.depth_min, view.depth_max);
  }
  EvaluatedMethod Result() const {
    EvaluatedMethod result;
    result.name = name;
    result.width = width, result.height = height;
    result.views = views;
    result.seconds = seconds;
    for (size_t i = 0; i < meters.size(); ++i) result.metrics[i] = meters[i].Metrics();
    return result;
  }
};

// For the table notes: the coarse stage's input size, when it is limited.
std::string CoarseSizeText(const EvaluateNetworkOptions& o) {
  return o.coarse_max_image_size > 0
             ? ", coarse stage on images decimated to at most " + std::to_string(o.coarse_max_image_size) + " px"
             : "";
}

// For the table notes: the plane sweep's planes and windows.
std::string SweepText(const EvaluateNetworkOptions& o) {
  return std::string(", the plane sweep's planes ") +
         (o.sweep.inverse_depth ? "even in inverse depth" : "even in depth") + ", " + o.sweep.WindowDescription();
}

// The rows of one evaluation, and how the network's variance treated the sources (resolved from the weights).
struct Evaluation {
  std::vector<EvaluatedMethod> methods;
  int drop_worst_sources = 0;
  MissBudget last_iteration_misses;  // where the last iteration's map misses (within 1 %), by pixel class
};

// For the table notes: the network's occlusion handling, when it is on.
std::string DropText(const Evaluation& evaluation) {
  return evaluation.drop_worst_sources > 0
             ? ", the network's variance leaves out the " + std::to_string(evaluation.drop_worst_sources) +
                   " worst-matching source(s) per sample while two remain"
             : "";
}

void DumpView(const std::string& folder, size_t index, const EvalView& view, const DepthEstimate& coarse,
              const DepthEstimate& network, const DepthEstimate& sweep) {
  std::filesystem::create_directories(folder);
  std::string stem = std::to_string(index) + "_" + view.name;
  std::replace(stem.begin(), stem.end(), ' ', '_');
  const cv::Mat network_depth(network.height, network.width, CV_32F, const_cast<float*>(network.depth.data()));
  const cv::Mat sweep_depth(sweep.height, sweep.width, CV_32F, const_cast<float*>(sweep.depth.data()));
  const cv::Size size = view.ground_truth.size();
  const std::vector<std::pair<std::string, cv::Mat>> images = {
      {"image", view.reference.image},
      {"truth", DepthImage(view.ground_truth, view.depth_min, view.depth_max, size)},
      {"sources_seeing", view.sources_seeing},
      {"network", DepthImage(network_depth, view.depth_min, view.depth_max, size)},
      {"network_error", ErrorImage(network_depth, view.ground_truth)},
      {"sweep", DepthImage(sweep_depth, view.depth_min, view.depth_max, size)},
      {"sweep_error", ErrorImage(sweep_depth, view.ground_truth)}};
  for (const auto& [name, image] : images) {
    if (image.empty()) continue;
    const std::string path = folder + "/" + stem + "_" + name + ".png";
    if (!cv::imwrite(path, image)) throw std::runtime_error(path + ": cannot write");
  }
  // The same maps as numbers (COLMAP's .bin format, each at its own resolution), for offline analysis.
  const std::vector<std::pair<std::string, MatFile>> maps = {
      {"truth", DepthMatToMatFile(view.ground_truth)},
      {"seen_truth", DepthMatToMatFile(view.seen_ground_truth)},
      {"all_seen_truth", DepthMatToMatFile(view.all_seen_ground_truth)},
      {"coarse", DepthVectorToMatFile(coarse.width, coarse.height, coarse.depth)},
      {"network", DepthVectorToMatFile(network.width, network.height, network.depth)},
      {"network_coarse_confidence", DepthVectorToMatFile(network.width, network.height, network.coarse_confidence)},
      {"network_flow_confidence", DepthVectorToMatFile(network.width, network.height, network.flow_confidence)},
      {"sweep", DepthVectorToMatFile(sweep.width, sweep.height, sweep.depth)},
      {"sweep_confidence", DepthVectorToMatFile(sweep.width, sweep.height, sweep.coarse_confidence)}};
  for (const auto& [name, mat] : maps)
    if (!mat.empty()) WriteMatFile(folder + "/" + stem + "_" + name + ".bin", mat);
  const std::string range_path = folder + "/" + stem + "_depth_range.txt";
  std::ofstream range(range_path);
  range << std::setprecision(9) << view.depth_min << " " << view.depth_max << "\n";
  if (!range) throw std::runtime_error(range_path + ": cannot write");
}

Evaluation Evaluate(const std::vector<EvalView>& views, const EvaluateNetworkOptions& o, const NetworkConfig& schedule,
                    int max_image_size, const std::vector<double>& thresholds) {
  const int iterations = schedule.num_flow_iterations();
  std::vector<std::unique_ptr<DepthEstimator>> estimators;
  // Rows: coarse, flow_1..K, plane sweep, then both after the same photometric filter.
  Evaluation evaluation;
  std::vector<std::pair<std::string, PhotometricRefinementOptions>> refinements;
  if (o.refinement.Enabled()) refinements.emplace_back("", o.refinement);
  for (const std::string& variant : o.refinement_variants)
    refinements.emplace_back(variant, o.refinement.WithOverrides(variant));
  std::vector<Method> methods(iterations + 4 + refinements.size());
  for (Method& method : methods) method.meters.fill(DepthAccuracyMeter(thresholds));
  for (int k = 0; k <= iterations; ++k) {
    DepthEstimatorOptions options;
    options.network = schedule;
    options.network.flow_scales.resize(k);
    options.network.flow_step_fractions.resize(k);
    options.max_image_size = max_image_size;
    options.coarse_max_image_size = o.coarse_max_image_size;
    options.drop_worst_sources = o.drop_worst_sources;
    options.num_threads = o.num_threads;
    options.fused_kernels = o.fused_kernels;
    options.bfloat16 = o.bfloat16;
    options.use_cuda = false;
    estimators.push_back(DepthEstimator::Create(options, o.weights_path));
    evaluation.drop_worst_sources = estimators.back()->options().network.drop_worst_sources;  // one per weights file
    methods[k].name = k == 0 ? "coarse" : "flow_" + std::to_string(k);
  }
  Method& baseline = methods[iterations + 1];
  Method& filtered_network = methods[iterations + 2];
  Method& filtered_baseline = methods[iterations + 3];
  baseline.name = "plane sweep NCC";
  filtered_network.name = methods[iterations].name + ", filtered";
  filtered_baseline.name = "plane sweep NCC, filtered";
  for (size_t i = 0; i < refinements.size(); ++i) {
    const std::string& variant = refinements[i].first;
    methods[iterations + 4 + i].name =
        methods[iterations].name + ", NCC-refined" + (variant.empty() ? "" : " (" + variant + ")");
  }
  PhotometricFilterOptions filter;
  filter.min_confidence = {o.min_confidence};
  PlaneSweepOptions sweep = o.sweep;
  sweep.num_planes = o.num_depth_planes;

  for (size_t v = 0; v < views.size(); ++v) {
    const EvalView& view = views[v];
    // The last iteration first: its resolution is the one every map is scored at.
    const DepthEstimate final_estimate =
        estimators[iterations]->Estimate(view.reference, view.sources, view.depth_min, view.depth_max);
    const int width = final_estimate.width, height = final_estimate.height;
    DepthEstimate coarse_estimate;            // for the dump
    std::vector<float> coarse_on_final_grid;  // for the miss budget
    for (int k = 0; k <= iterations; ++k) {
      const DepthEstimate estimate =
          k == iterations ? final_estimate
                          : estimators[k]->Estimate(view.reference, view.sources, view.depth_min, view.depth_max);
      if (k == 0) coarse_estimate = estimate;
      std::vector<float> resampled = ResampleNearest(estimate.depth, estimate.width, estimate.height, width, height);
      methods[k].Add(width, height, resampled, view);
      if (k == 0) coarse_on_final_grid = std::move(resampled);
      methods[k].seconds += estimate.seconds;
      ++methods[k].views;
      methods[k].width = estimate.width, methods[k].height = estimate.height;
    }
    // As patch_match_stereo refines: on the map upsampled to the network's image size, then scored on this grid.
    const cv::Size image_size = NetworkImageSize(view.reference.image.cols, view.reference.image.rows, max_image_size);
    MatFile upsampled;
    if (!refinements.empty()) {
      upsampled = UpsampleDepthMap(DepthVectorToMatFile(width, height, final_estimate.depth), image_size.width,
                                   image_size.height);
    }
    const cv::Mat upsampled_map(image_size, CV_32F, upsampled.data().data());
    for (size_t i = 0; i < refinements.size(); ++i) {
      Method& refined = methods[iterations + 4 + i];
      const auto start = std::chrono::steady_clock::now();
      const cv::Mat refined_map =
          RefineDepthMapPhotometrically(view.reference, view.sources, upsampled_map, refinements[i].second).depth;
      const std::vector<float> on_grid =
          ResampleNearest(std::vector<float>(refined_map.begin<float>(), refined_map.end<float>()), image_size.width,
                          image_size.height, width, height);
      refined.Add(width, height, on_grid, view);
      refined.seconds +=
          final_estimate.seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ++refined.views;
      refined.width = width, refined.height = height;
    }
    evaluation.last_iteration_misses.Add(width, height, final_estimate.depth, coarse_on_final_grid, view.ground_truth,
                                         view.seen_ground_truth, view.all_seen_ground_truth, view.depth_min,
                                         view.depth_max);
    // Baseline at the network's input size, then sampled at the final grid (pixel c -> input pixel c * W / w).
    const DepthEstimate sweep_estimate =
        EstimateByPlaneSweep(view.reference, view.sources, view.depth_min, view.depth_max, sweep, max_image_size);
    const double sweep_seconds = sweep_estimate.seconds;
    baseline.seconds += sweep_seconds;
    const std::vector<float> sampled =
        ResampleNearest(sweep_estimate.depth, sweep_estimate.width, sweep_estimate.height, width, height);
    baseline.Add(width, height, sampled, view);
    ++baseline.views;
    baseline.width = width, baseline.height = height;

    // The same photometric filter on both: network (coarse and flow confidence), baseline (its cost-curve confidence).
    MatFile network_depth = DepthVectorToMatFile(width, height, final_estimate.depth);
    const bool has_flow = !final_estimate.flow_confidence.empty();
    MatFile network_confidence(width, height, has_flow ? 2 : 1);
    for (int r = 0; r < height; ++r)
      for (int c = 0; c < width; ++c) {
        const size_t i = static_cast<size_t>(r) * width + c;
        network_confidence.at(r, c, 0) = final_estimate.coarse_confidence[i];
        if (has_flow) network_confidence.at(r, c, 1) = final_estimate.flow_confidence[i];
      }
    ApplyPhotometricFilter(network_confidence, filter, &network_depth, view.name + " network confidence");
    filtered_network.Add(width, height, network_depth.data(), view);
    filtered_network.seconds += final_estimate.seconds;
    ++filtered_network.views;
    filtered_network.width = width, filtered_network.height = height;
    MatFile baseline_depth = DepthVectorToMatFile(width, height, sampled);
    const std::vector<float> sampled_confidence =
        ResampleNearest(sweep_estimate.coarse_confidence, sweep_estimate.width, sweep_estimate.height, width, height);
    ApplyPhotometricFilter(DepthVectorToMatFile(width, height, sampled_confidence), filter, &baseline_depth,
                           view.name + " sweep confidence");
    filtered_baseline.Add(width, height, baseline_depth.data(), view);
    filtered_baseline.seconds += sweep_seconds;
    ++filtered_baseline.views;
    filtered_baseline.width = width, filtered_baseline.height = height;
    if (!o.dump_path.empty()) DumpView(o.dump_path, v, view, coarse_estimate, final_estimate, sweep_estimate);
    // Per view, so that the failures can be traced to scene kinds.
    DepthAccuracyMeter view_network(thresholds), view_baseline(thresholds);
    view_network.Add(width, height, final_estimate.depth, view.ground_truth, view.depth_min, view.depth_max);
    view_baseline.Add(width, height, sampled, view.ground_truth, view.depth_min, view.depth_max);
    std::printf("Evaluated view %zu / %zu (%s) in %.1fs, within %g %%: %s %.3f, plane sweep %.3f; %.1f %% seen\n",
                v + 1, views.size(), view.name.c_str(), final_estimate.seconds, 100 * thresholds.at(1),
                methods[iterations].name.c_str(), view_network.Metrics().accurate_fraction_relative.at(1),
                view_baseline.Metrics().accurate_fraction_relative.at(1), 100 * view.seen_share);
    std::fflush(stdout);
  }
  for (const Method& method : methods) evaluation.methods.push_back(method.Result());
  return evaluation;
}

std::string Table(const std::string& title, const std::vector<EvaluatedMethod>& methods, const std::string& note,
                  PixelSet pixels = PixelSet::kValid) {
  std::ostringstream out;
  out << "### " << title << "\n\n"
      << note << "\n\n"
      << "| stage | map | mean abs err / range | median abs err / range | mean abs err / depth |";
  const std::vector<double>& thresholds = methods.at(0).Metrics(PixelSet::kValid).relative_thresholds;
  for (double t : thresholds) out << " within " << 100 * t << " % |";
  out << " completeness | s / view |\n|---|---|---:|---:|---:|";
  for (size_t i = 0; i < thresholds.size(); ++i) out << "---:|";
  out << "---:|---:|\n";
  char cell[128];
  for (const EvaluatedMethod& m : methods) {
    const DepthMetrics& metrics = m.Metrics(pixels);
    std::snprintf(cell, sizeof(cell), "| %s | %dx%d | %.4f | %.4f | %.4f |", m.name.c_str(), m.width, m.height,
                  metrics.mean_range_error, metrics.median_range_error, metrics.mean_relative_error);
    out << cell;
    for (double fraction : metrics.accurate_fraction_relative) {
      std::snprintf(cell, sizeof(cell), " %.3f |", fraction);
      out << cell;
    }
    std::snprintf(cell, sizeof(cell), " %.3f | %.2f |\n", metrics.completeness, m.views ? m.seconds / m.views : 0.0);
    out << cell;
  }
  return out.str();
}

std::string SeenNote(const SeenCounts& counts, double tolerance, PixelSet pixels) {
  const size_t seen = pixels == PixelSet::kSeenByAll ? counts.seen_by_all : counts.seen_by_some;
  std::ostringstream note;
  note.precision(1);
  note << std::fixed << "The same maps scored only where the ground truth is seen by "
       << (pixels == PixelSet::kSeenByAll ? "every" : "at least one") << " source (in its image and within "
       << 100 * tolerance << " % of its own ground truth): " << (counts.valid ? 100.0 * seen / counts.valid : 0.0)
       << " % of the ground-truth pixels.";
  note << (pixels == PixelSet::kSeenByAll ? " Here no source is occluded or out of frame."
                                          : " The rest no stereo method measures.");
  return note.str();
}

// The evaluation view of a real sample: its sources registered first when asked, then which pixels they see.
EvalView RealEvalView(TrainingSample sample, const std::string& name, bool register_poses, SeenCounts* counts,
                      TumRegistration* registration) {
  if (register_poses) RegisterSources(&sample, name, registration);
  EvalView view;
  view.name = name;
  view.reference = std::move(sample.reference);
  view.sources = std::move(sample.sources);
  view.depth_min = sample.depth_min;
  view.depth_max = sample.depth_max;
  view.ground_truth = sample.depth;
  AddSeenGroundTruth(&view, sample.source_depths, kRealSeenTolerance, counts);
  return view;
}

// The synthetic views of the split: rendered held-out scenes, two reference views a scene.
std::vector<EvalView> SyntheticViews(const EvaluateNetworkOptions& o, const TrainingDataOptions& data,
                                     SeenCounts* counts) {
  TrainingSampleGenerator test(data, o.split == "test" ? DataSplit::kTest : DataSplit::kValidation, o.seed);
  std::vector<EvalView> views;
  for (int i = 0; i < o.num_samples; ++i) {
    SampleInfo info;
    TrainingSample sample = test.Sample(i, &info);
    EvalView view;
    view.name =
        info.kind + " " + std::to_string(info.scene_seed & 0xffffffffu) + " view " + std::to_string(info.reference);
    view.reference = sample.reference;
    view.sources = sample.sources;
    view.depth_min = sample.depth_min;
    view.depth_max = sample.depth_max;
    view.ground_truth = sample.depth;
    AddSeenGroundTruth(&view, sample.source_depths, kRenderedSeenTolerance, counts);
    views.push_back(std::move(view));
  }
  return views;
}

// The first `count` TUM pairs as they are: the first image the reference, the second its source, at full size.
std::vector<EvalView> TumViews(const std::string& root, int count, bool register_poses, SeenCounts* counts,
                               TumRegistration* registration) {
  RealSceneReadOptions read;
  read.merge_shared_frames = false;
  read.max_samples = count;
  RealSampleOptions options;
  options.max_image_size = -1;  // Evaluate scales the network's input
  options.max_sources = 1;
  options.min_source_overlap = 0;
  std::vector<EvalView> views;
  for (const RealScene& pair : ReadRealScenes(root, read))
    views.push_back(RealEvalView(LoadRealSample(pair, 0, options), pair.name, register_poses, counts, registration));
  return views;
}

// Every frame of the TUM scenes of 3+ frames (samples merged by their shared frames) as a reference, its sources
// the frames that see most of it; poses as given, the range from the ground truth's percentiles x0.75 / x1.25.
std::vector<EvalView> TumMultiViewViews(const std::string& root, const EvaluateNetworkOptions& o, SeenCounts* counts,
                                        int* num_scenes, TumRegistration* registration) {
  const std::vector<RealScene> scenes = ReadRealScenes(root);
  RealSampleOptions options;
  options.max_image_size = o.tum_max_image_size;
  options.max_sources = o.tum_multiview_sources;
  const std::vector<RealViewRef> all = ListRealViews(scenes, options, 3);
  if (all.empty()) throw std::runtime_error(root + ": no scene of 3 or more frames (samples sharing a frame)");
  std::vector<EvalView> views;
  std::vector<int> used_scenes;
  for (const RealViewRef& ref : SpreadViews(all, o.tum_multiview_views)) {
    const RealScene& scene = scenes[ref.scene];
    TrainingSample sample = LoadRealSample(scene, ref.reference, options);
    const std::string name = scene.frames[ref.reference].sample + "/" +
                             std::filesystem::path(scene.frames[ref.reference].image_path).filename().string() + " (" +
                             std::to_string(sample.sources.size()) + " sources)";
    views.push_back(RealEvalView(std::move(sample), name, o.tum_register_poses, counts, registration));
    if (std::find(used_scenes.begin(), used_scenes.end(), ref.scene) == used_scenes.end())
      used_scenes.push_back(ref.scene);
  }
  *num_scenes = static_cast<int>(used_scenes.size());
  return views;
}

// The set's result from its evaluation and views; `markdown` its tables.
EvaluatedSet MakeSet(const std::string& title, size_t num_views, Evaluation evaluation, const SeenCounts& counts,
                     std::string markdown) {
  EvaluatedSet set;
  set.title = title;
  set.num_views = static_cast<int>(num_views);
  set.methods = std::move(evaluation.methods);
  set.drop_worst_sources = evaluation.drop_worst_sources;
  set.seen_by_some_share = counts.valid ? static_cast<double>(counts.seen_by_some) / counts.valid : 0.0;
  set.seen_by_all_share = counts.valid ? static_cast<double>(counts.seen_by_all) / counts.valid : 0.0;
  set.markdown = std::move(markdown);
  return set;
}

}  // namespace

NetworkEvaluation EvaluateNetwork(const EvaluateNetworkOptions& o) {
  o.Check();
  const NetworkConfig schedule = o.Schedule();

  NetworkEvaluation result;
  if (o.num_samples > 0) {
    TrainingDataOptions data;
    data.width = o.image_width;
    data.height = o.image_height;
    data.num_views = o.num_views;
    data.samples_per_scene = 2;
    data.max_far_stretch = o.max_far_stretch;
    data.min_near_stretch = o.min_near_stretch;
    data.Check();
    SeenCounts counts;
    const std::vector<EvalView> views = SyntheticViews(o, data, &counts);
    std::printf("Rendered %zu synthetic %s views\n", views.size(), o.split.c_str());
    const Evaluation evaluation = Evaluate(views, o, schedule, -1, kSyntheticThresholds);
    const std::vector<EvaluatedMethod>& methods = evaluation.methods;
    std::ostringstream note;
    note << views.size() << " held-out synthetic views (" << o.split
         << " split: scene seeds and photos training never sees; kinds "
         << "in rotation), " << o.image_width << "x" << o.image_height << ", " << o.num_views - 1 << " sources by the "
         << "geometric MVSNet score, D = " << o.num_depth_planes
         << (schedule.depth_spacing == DepthSpacing::kInverse ? " planes in inverse depth" : "") << CoarseSizeText(o)
         << SweepText(o) << DropText(evaluation) << ", depth range = GT 1st/99th percentiles ";
    note << data.DepthRangeStretchText() << (data.StretchesDepthRange() ? " (drawn per view). " : ". ");
    note << "Every map scored at the final iteration's resolution; weights " << o.weights_path << ".";
    const std::string title = o.split == "test" ? "Synthetic test scenes" : "Synthetic validation scenes";
    std::ostringstream tables;
    tables << Table(title, methods, note.str()) << "\n"
           << Table(title + ", pixels a source sees", methods,
                    SeenNote(counts, kRenderedSeenTolerance, PixelSet::kSeenBySome), PixelSet::kSeenBySome)
           << "\n"
           << Table(title + ", pixels every source sees", methods,
                    SeenNote(counts, kRenderedSeenTolerance, PixelSet::kSeenByAll), PixelSet::kSeenByAll)
           << "\n### " << title << ", where " << methods[schedule.num_flow_iterations()].name << " misses\n\n"
           << "Each valid pixel in the first class that holds: no source sees it; a depth edge (a truth more than "
              "5 % away within 2 map pixels); the coarse depth more than 5 % of the range off; seen by some "
              "sources; seen by all (evaluation/miss_budget.h).\n\n"
           << evaluation.last_iteration_misses.Table() << "\n";
    result.sets.push_back(MakeSet(title, views.size(), evaluation, counts, tables.str()));
  }
  if (!o.tum_path.empty() && o.tum_pairs > 0) {
    SeenCounts counts;
    TumRegistration registration;
    const std::vector<EvalView> views = TumViews(o.tum_path, o.tum_pairs, o.tum_register_poses, &counts, &registration);
    std::printf("Read %zu TUM RGB-D pairs\n", views.size());
    const Evaluation evaluation = Evaluate(views, o, schedule, o.tum_max_image_size, kTumThresholds);
    const std::vector<EvaluatedMethod>& methods = evaluation.methods;
    std::ostringstream note;
    note << views.size() << " TUM RGB-D pairs (validation only), 640x480 scaled to " << o.tum_max_image_size << " px"
         << CoarseSizeText(o) << SweepText(o) << DropText(evaluation)
         << ", one source, Kinect ground truth (about 1 % noise), depth range from the GT percentiles x0.75 / x1.25. ";
    note << RegistrationText(o.tum_register_poses, registration);
    const std::string title = "TUM RGB-D pairs (real images)";
    std::ostringstream tables;
    tables << Table(title, methods, note.str()) << "\n"
           << Table("TUM RGB-D pairs, pixels the source sees", methods,
                    SeenNote(counts, kRealSeenTolerance, PixelSet::kSeenBySome), PixelSet::kSeenBySome)
           << "\n";
    result.sets.push_back(MakeSet(title, views.size(), evaluation, counts, tables.str()));
  }
  if (!o.tum_path.empty() && o.tum_multiview_views != 0) {
    SeenCounts counts;
    int num_scenes = 0;
    TumRegistration registration;
    const std::vector<EvalView> views = TumMultiViewViews(o.tum_path, o, &counts, &num_scenes, &registration);
    size_t sources = 0;
    for (const EvalView& view : views) sources += view.sources.size();
    std::printf("Read %zu reference views of %d TUM multi-view scenes\n", views.size(), num_scenes);
    const Evaluation evaluation = Evaluate(views, o, schedule, o.tum_max_image_size, kTumThresholds);
    std::ostringstream note;
    note.precision(2);
    note << views.size() << " reference views of " << num_scenes
         << " real multi-view scenes (TUM RGB-D pairs that share a frame, merged: 3-6 frames of one sequence; "
            "validation only), 640x480 scaled to "
         << o.tum_max_image_size << " px" << CoarseSizeText(o) << SweepText(o) << DropText(evaluation) << ", "
         << std::fixed << static_cast<double>(sources) / views.size()
         << " sources a view on average (the frames that see most of the reference, at most " << o.tum_multiview_sources
         << "), Kinect ground truth (about 1 % noise), depth range from the GT percentiles x0.75 / x1.25. "
         << RegistrationText(o.tum_register_poses, registration);
    const std::string title = "TUM RGB-D multi-view scenes (real images)";
    std::ostringstream tables;
    tables << Table(title, evaluation.methods, note.str()) << "\n"
           << Table("TUM RGB-D multi-view scenes, pixels a source sees", evaluation.methods,
                    SeenNote(counts, kRealSeenTolerance, PixelSet::kSeenBySome), PixelSet::kSeenBySome)
           << "\n";
    result.sets.push_back(MakeSet(title, views.size(), evaluation, counts, tables.str()));
  }
  for (const EvaluatedSet& set : result.sets) result.markdown += set.markdown;
  return result;
}

}  // namespace mvs
