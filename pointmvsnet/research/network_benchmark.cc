// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/research/network_benchmark.h"

#include "colmap_plugin/formats/option_values.h"
#include "pointmvsnet/compute_peak.h"
#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/methods/photometric_refinement.h"
#include "pointmvsnet/methods/plane_sweep_method.h"
#include "pointmvsnet/methods/plane_sweep_stereo.h"
#include "pointmvsnet/research/plane_scene.h"

#include <malloc.h>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

// jemalloc's control interface, resolved only when the binary links jemalloc (colmap_plugin/commands/CMakeLists.txt).
extern "C" int mallctl(const char* name, void* oldp, size_t* oldlenp, void* newp, size_t newlen) __attribute__((weak));

namespace mvs {
namespace {

constexpr double kBenchmarkPlaneDepth = 10.0;  // the rendered plane; every depth range below is 7-14

// Peak resident memory since the last reset (Linux: VmHWM, reset through /proc/self/clear_refs).
int64_t ReadKilobytes(const std::string& key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind(key + ":", 0) == 0) return std::stoll(line.substr(key.size() + 1));
  return -1;
}
void ResetPeakMemory() { std::ofstream("/proc/self/clear_refs") << "5"; }

// The network keeps freed memory in the heap (KeepFreedMemory), so resident memory only grows; a stage's
// own peak is the heap's bytes in use, sampled every 2 ms by a background thread.
class HeapPeakSampler {
 public:
  HeapPeakSampler()
      : thread_([this] {
          while (!stop_) {
            const int64_t used = InUse();
            int64_t peak = peak_.load();
            while (used > peak && !peak_.compare_exchange_weak(peak, used)) {
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
          }
        }) {}
  ~HeapPeakSampler() {
    stop_ = true;
    thread_.join();
  }
  static int64_t InUse() {
    if (mallctl != nullptr) {  // jemalloc linked in: glibc's mallinfo2 would count nothing
      uint64_t epoch = 1;
      size_t size = sizeof(epoch);
      mallctl("epoch", &epoch, &size, &epoch, size);  // refreshes the statistics
      size_t allocated = 0;
      size = sizeof(allocated);
      if (mallctl("stats.allocated", &allocated, &size, nullptr, 0) == 0) return static_cast<int64_t>(allocated);
    }
    const struct mallinfo2 info = mallinfo2();
    return static_cast<int64_t>(info.uordblks + info.hblkhd);
  }
  void Reset() { peak_ = InUse(); }
  int64_t Peak() const { return std::max(peak_.load(), InUse()); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> peak_{0};
  std::thread thread_;
};

// `repeats` Estimate calls; the stage and whole-call times of the result are the medians (this VM's neighbours
// make single runs vary by up to 30 %), the rest is the last call's.
DepthEstimate MedianEstimate(DepthEstimator& estimator, const research::PlaneScene& scene, int repeats) {
  std::vector<DepthEstimate> runs;
  for (int i = 0; i < repeats; ++i) runs.push_back(estimator.Estimate(scene.reference, scene.sources, 7.0, 14.0));
  const auto median = [](std::vector<double> values) {
    std::sort(values.begin(), values.end());
    return values[values.size() / 2];
  };
  DepthEstimate result = runs.back();
  std::vector<double> whole;
  for (const DepthEstimate& run : runs) whole.push_back(run.seconds);
  result.seconds = median(whole);
  for (size_t s = 0; s < result.stages.size(); ++s) {
    std::vector<double> stage;
    for (const DepthEstimate& run : runs) stage.push_back(run.stages[s].seconds);
    result.stages[s].seconds = median(stage);
  }
  return result;
}

// The median seconds of `repeats` calls of `run` on `num_threads` OpenCV threads.
double MedianSecondsOnThreads(const std::function<void()>& run, int num_threads, int repeats) {
  const int threads_before = cv::getNumThreads();
  cv::setNumThreads(num_threads);
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    run();
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  cv::setNumThreads(threads_before);
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

// The classical stages patch_match_stereo runs beside the network, on the same scene: the plane sweep (its
// sweep candidate, and the plane_sweep method) over the network's planes, and the photometric refinement of a
// depth 5 % off the plane at the image's size. Each on all threads, then on one (the baseline: both before
// their hypotheses ran in parallel), with a check that both give the same maps.
std::string ClassicalStageTimes(const research::PlaneScene& scene, const NetworkBenchmarkOptions& options) {
  const int threads = options.num_threads > 0 ? options.num_threads : cv::getNumberOfCPUs();
  const cv::Size size = scene.reference.image.size();
  const InputView reference = ViewAtSize(scene.reference, size);
  std::vector<InputView> sources;
  for (const InputView& source : scene.sources) sources.push_back(ViewAtSize(source, size));
  PlaneSweepOptions sweep_options;
  sweep_options.num_planes = options.num_depth_planes;
  const cv::Mat start_depth(size, CV_32F, cv::Scalar(1.05 * kBenchmarkPlaneDepth));
  const PhotometricRefinementOptions refinement_options;
  std::ostringstream text;
  text << "\nClassical stages (" << sources.size() << " sources, median of " << options.repeats << " calls), on "
       << threads << " threads against one thread (the baseline):\n\n"
       << "| stage | seconds | one thread s | ratio | maps identical |\n|---|---:|---:|---:|---|\n";
  // One table row: `run` timed on all threads and on one, and whether both gave the same depth map.
  const auto row = [&](const std::string& stage, const std::function<cv::Mat()>& run) {
    cv::Mat parallel, serial;
    const double parallel_seconds = MedianSecondsOnThreads([&] { parallel = run(); }, threads, options.repeats);
    const double serial_seconds = MedianSecondsOnThreads([&] { serial = run(); }, 1, options.repeats);
    const bool identical = cv::norm(parallel, serial, cv::NORM_INF) == 0;
    char line[256];
    std::snprintf(line, sizeof(line), "| %s | %.2f | %.2f | %.2f | %s |\n", stage.c_str(), parallel_seconds,
                  serial_seconds, parallel_seconds / serial_seconds, identical ? "yes" : "NO");
    text << line;
  };
  const std::string window = std::to_string(2 * sweep_options.WindowRadiusFor(size) + 1);
  row("plane sweep (" + std::to_string(options.num_depth_planes) + " planes, " + window + "x" + window + " NCC)",
      [&] { return PlaneSweepStereo(reference, sources, 7.0, 14.0, sweep_options).depth; });
  row("photometric refinement (" + std::to_string(refinement_options.rounds) + " rounds, at " +
          std::to_string(size.width) + "x" + std::to_string(size.height) + ")",
      [&] { return RefineDepthPhotometrically(reference, sources, start_depth, refinement_options).depth; });

  // The network's sweep candidates (the default window and the further shares of the defaults): one pass that shares
  // the warps against one sweep per window (the baseline), both on all threads.
  std::vector<int> radii = {sweep_options.WindowRadiusFor(size)};
  std::string windows = window + "x" + window;
  for (const double share : kDefaultExtraSweepWindowShares) {
    PlaneSweepOptions extra = sweep_options;
    extra.window_share = share;
    radii.push_back(extra.WindowRadiusFor(size));
    windows += ", " + std::to_string(2 * radii.back() + 1) + "x" + std::to_string(2 * radii.back() + 1);
  }
  std::vector<PlaneSweepResult> shared, separate;
  const double shared_seconds = MedianSecondsOnThreads(
      [&] { shared = PlaneSweepStereoWindows(reference, sources, 7.0, 14.0, sweep_options, radii); }, threads,
      options.repeats);
  const double separate_seconds = MedianSecondsOnThreads(
      [&] {
        separate.clear();
        for (const int radius : radii) {
          PlaneSweepOptions alone = sweep_options;
          alone.window_radius = radius;
          separate.push_back(PlaneSweepStereo(reference, sources, 7.0, 14.0, alone));
        }
      },
      threads, options.repeats);
  bool identical = shared.size() == separate.size();
  for (size_t k = 0; identical && k < shared.size(); ++k) {
    identical = cv::norm(shared[k].depth, separate[k].depth, cv::NORM_INF) == 0 &&
                cv::norm(shared[k].confidence, separate[k].confidence, cv::NORM_INF) == 0;
  }
  text << "\nThe network's " << radii.size() << " sweep candidates (" << windows << "), on " << threads
       << " threads: one pass sharing the warps against one sweep per window (the baseline):\n\n"
       << "| stage | one pass s | one sweep per window s | ratio | maps identical |\n|---|---:|---:|---:|---|\n";
  char line[256];
  std::snprintf(line, sizeof(line), "| %zu plane sweeps | %.2f | %.2f | %.2f | %s |\n", radii.size(), shared_seconds,
                separate_seconds, shared_seconds / separate_seconds, identical ? "yes" : "NO");
  text << line;

  // The same one pass, folding each batch of planes into the winners as it is swept, against holding every plane's
  // maps and taking the winners after (the baseline): time and the heap's peak above what it held before.
  std::vector<PlaneSweepResult> held;
  PlaneSweepOptions hold = sweep_options;
  hold.hold_cost_volumes = true;
  const auto heap_peak_megabytes = [&](const std::function<void()>& run) {
    HeapPeakSampler sampler;
    const int64_t before = HeapPeakSampler::InUse();
    sampler.Reset();
    run();
    return (sampler.Peak() - before) / 1e6;
  };
  const double held_seconds = MedianSecondsOnThreads(
      [&] { held = PlaneSweepStereoWindows(reference, sources, 7.0, 14.0, hold, radii); }, threads, options.repeats);
  const double folded_megabytes = heap_peak_megabytes(
      [&] { shared = PlaneSweepStereoWindows(reference, sources, 7.0, 14.0, sweep_options, radii); });
  const double held_megabytes =
      heap_peak_megabytes([&] { held = PlaneSweepStereoWindows(reference, sources, 7.0, 14.0, hold, radii); });
  bool same_depth = held.size() == shared.size();
  for (size_t k = 0; same_depth && k < held.size(); ++k)
    same_depth = cv::norm(held[k].depth, shared[k].depth, cv::NORM_INF) == 0;
  text << "\nThe same pass folding each batch of planes into the winners as it is swept, against holding every "
          "plane's maps (the baseline), on "
       << threads << " threads (heap: its peak above what it held before):\n\n"
       << "| stage | folded s | held s | ratio | folded heap MB | held heap MB | ratio | depth identical |\n"
       << "|---|---:|---:|---:|---:|---:|---:|---|\n";
  std::snprintf(line, sizeof(line), "| %zu plane sweeps | %.2f | %.2f | %.2f | %.0f | %.0f | %.2f | %s |\n",
                radii.size(), shared_seconds, held_seconds, shared_seconds / held_seconds, folded_megabytes,
                held_megabytes, folded_megabytes / held_megabytes, same_depth ? "yes" : "NO");
  text << line;

  // The test of which windows a source sees, for one plane's warp of one source and the candidates' windows: runs
  // of its seen rows solved from the homography (the sweep's) against warping a mask and box sums of it (the
  // baseline: the sweep before 0.7.2, the refinement's form).
  {
    const cv::Mat ref = GrayFloatImage(reference.image);
    const cv::Mat source = GrayFloatImage(sources.front().image);
    cv::Mat warped;
    const cv::Matx33d shift(1.01, 0.01, 0.03 * size.width, -0.01, 1.0, 0.02 * size.height, 1e-5, 0, 1);
    cv::warpPerspective(source, warped, shift, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, 0);
    const cv::Mat ones = cv::Mat::ones(source.size(), CV_32F);
    std::vector<cv::Mat> means, variances;
    for (const int radius : radii) {
      means.push_back(WindowMean(ref, radius));
      variances.push_back(WindowVariance(ref, means.back(), radius));
    }
    std::vector<cv::Mat> by_runs(radii.size()), by_box(radii.size());
    const int calls = 10 * options.repeats;
    const double runs_seconds =
        MedianSecondsOnThreads(
            [&] {
              for (int call = 0; call < calls; ++call) {
                const SeenRuns runs = SeenRuns::FromHomography(shift, source.size(), size);
                for (size_t k = 0; k < radii.size(); ++k)
                  by_runs[k] = WindowNccWhereSeen(ref, means[k], variances[k], warped, runs, radii[k], -2.0f);
              }
            },
            1, options.repeats) /
        calls;
    const double box_seconds =
        MedianSecondsOnThreads(
            [&] {
              for (int call = 0; call < calls; ++call) {
                cv::Mat mask;
                cv::warpPerspective(ones, mask, shift, size, cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                                    cv::BORDER_CONSTANT, 0);
                for (size_t k = 0; k < radii.size(); ++k)
                  by_box[k] = WindowNccWhereSeen(ref, means[k], variances[k], warped, mask, radii[k], -2.0f);
              }
            },
            1, options.repeats) /
        calls;
    bool same = true;
    for (size_t k = 0; k < radii.size(); ++k) same = same && cv::norm(by_runs[k], by_box[k], cv::NORM_INF) == 0;
    text << "\nOne plane's NCC maps of one source for the " << radii.size() << " windows (" << windows
         << "), one thread: the windows the source sees by runs of its rows solved from the homography (the sweep's) "
            "against a warped mask and its box sums (the baseline, the sweep before 0.7.2):\n\n"
         << "| stage | runs ms | warped mask ms | ratio | maps identical |\n|---|---:|---:|---:|---|\n";
    std::snprintf(line, sizeof(line), "| NCC where seen | %.2f | %.2f | %.2f | %s |\n", 1e3 * runs_seconds,
                  1e3 * box_seconds, runs_seconds / box_seconds, same ? "yes" : "NO");
    text << line;
  }

  // --PlaneSweep.semi_global 1 against the default winner-take-all (the baseline), one window, all threads.
  PlaneSweepOptions semi_global = sweep_options;
  semi_global.semi_global = true;
  const double semi_global_seconds = MedianSecondsOnThreads(
      [&] { PlaneSweepStereo(reference, sources, 7.0, 14.0, semi_global); }, threads, options.repeats);
  const double winner_seconds = MedianSecondsOnThreads(
      [&] { PlaneSweepStereo(reference, sources, 7.0, 14.0, sweep_options); }, threads, options.repeats);
  text << "\nThe plane sweep (" << window << "x" << window << ") with semi-global aggregation over "
       << semi_global.semi_global_options.num_paths << " paths (--PlaneSweep.semi_global 1), on " << threads
       << " threads, against winner-take-all (the baseline):\n\n"
       << "| stage | semi-global s | winner-take-all s | ratio |\n|---|---:|---:|---:|\n";
  std::snprintf(line, sizeof(line), "| plane sweep | %.2f | %.2f | %.2f |\n", semi_global_seconds, winner_seconds,
                semi_global_seconds / winner_seconds);
  text << line;
  return text.str();
}

}  // namespace

std::vector<std::pair<int, int>> NetworkBenchmarkOptions::Sizes() const {
  std::vector<std::pair<int, int>> result;
  std::stringstream in(sizes);
  std::string item;
  while (std::getline(in, item, ',')) {
    int w = 0, h = 0;
    if (std::sscanf(item.c_str(), "%dx%d", &w, &h) != 2 || w < 64 || h < 64)
      throw std::invalid_argument("benchmark_network: bad size '" + item + "' (want WxH, each >= 64)");
    result.emplace_back(w, h);
  }
  return result;
}
void NetworkBenchmarkOptions::Check() const {
  Sizes();
  if (repeats < 1) throw std::invalid_argument("benchmark_network: --Benchmark.repeats must be >= 1");
  if (num_views < 2) throw std::invalid_argument("benchmark_network: --Benchmark.num_views must be >= 2");
  CheckDropWorstSources(drop_worst_sources, "benchmark_network", "--Benchmark.drop_worst_sources");
  if (num_iterations < 0 || num_iterations > 4)
    throw std::invalid_argument("benchmark_network: --Benchmark.num_iterations must be in [0, 4]");
  CheckImageSizeLimit(coarse_max_image_size, "benchmark_network", "--Benchmark.coarse_max_image_size");
}

std::string RunNetworkBenchmark(const NetworkBenchmarkOptions& options) {
  options.Check();

  const ComputePeak peak = MeasureMatmulPeak(2048, 5, options.num_threads);
  std::ostringstream report;
  report << "Matmul peak: " << peak.gflops << " GFLOP/s (float32 " << peak.matrix_size << "^2, " << peak.num_threads
         << " threads)\n";
  const BlasLibraries blas = FindBlasLibraries();
  report << "BLAS (sgemm_): " << (blas.used.empty() ? "none" : blas.used) << "\n";
  if (blas.Shadowed())
    report << "Warning: this is not the system's libblas.so.3 (" << blas.system
           << "); a library linked directly shadows it and matrix products run slower\n";
  std::cout << report.str() << std::flush;

  DepthEstimatorOptions estimator_options;
  estimator_options.network.num_depth_planes = options.num_depth_planes;
  estimator_options.network.UseTestSchedule(options.num_iterations);
  estimator_options.chunk_points = options.chunk_points;
  estimator_options.num_threads = options.num_threads;
  estimator_options.bfloat16 = options.bfloat16;
  std::map<std::string, int64_t> stage_peak_bytes;
  HeapPeakSampler sampler;
  estimator_options.stage_observer = [&](const std::string& stage, bool begin) {
    if (begin)
      sampler.Reset();
    else
      stage_peak_bytes[stage] = sampler.Peak();
  };
  auto create = [&](int coarse_max_image_size, int drop_worst_sources, bool fused_kernels = true) {
    DepthEstimatorOptions o = estimator_options;
    // The reference is the inference of before the CPU kernels: the tensor path, in tiles of 2^18 points.
    if (!fused_kernels) o.chunk_points = int64_t{1} << 18;
    o.coarse_max_image_size = coarse_max_image_size;
    o.drop_worst_sources = drop_worst_sources;
    o.fused_kernels = fused_kernels;
    return options.weights_path.empty() ? DepthEstimator::CreateRandom(o, 1)
                                        : DepthEstimator::Create(o, options.weights_path);
  };
  const auto estimator = create(options.coarse_max_image_size, options.drop_worst_sources);
  // The reference of every ratio: the tensor path the CPU's inference kernels replace.
  const auto reference_estimator =
      options.reference ? create(options.coarse_max_image_size, options.drop_worst_sources, false) : nullptr;
  // The baseline for sizes the limit decimates.
  const auto full_coarse_estimator = create(-1, options.drop_worst_sources);
  const int drop_worst_sources = estimator->options().network.drop_worst_sources;
  // The baseline when sources are left out: the plain variance.
  const auto plain_estimator = drop_worst_sources > 0 ? create(options.coarse_max_image_size, 0) : nullptr;

  for (const auto& [width, height] : options.Sizes()) {
    std::vector<Eigen::Vector2d> baselines;
    for (int v = 1; v < options.num_views; ++v)
      baselines.emplace_back(0.05 * std::cos(v * 2.0), 0.05 * std::sin(v * 2.0));
    const research::PlaneScene scene = research::RenderPlaneScene(width, height, kBenchmarkPlaneDepth, baselines);
    std::cout << "\nRunning " << width << "x" << height << ", " << options.num_views << " views, "
              << options.num_depth_planes << " planes, " << options.num_iterations << " iterations..." << std::endl;
    std::string cold;
    if (options.warmup) {
      const DepthEstimate first = estimator->Estimate(scene.reference, scene.sources, 7.0, 14.0);
      char text[160];
      std::snprintf(text, sizeof(text),
                    "\nWarm-up (first) Estimate call: %.2f s (memory touched for the first time).\n", first.seconds);
      cold = text;
    }
    ResetPeakMemory();
    const DepthEstimate estimate = MedianEstimate(*estimator, scene, options.repeats);
    const int64_t whole_peak_kb = ReadKilobytes("VmHWM");
    const std::map<std::string, int64_t> estimate_peak_bytes = stage_peak_bytes;  // the runs below overwrite it
    // The reference after the measured run: jemalloc keeps pages resident, so its peak RSS is a high-water
    // mark over both, and the product's own is the one read above.
    DepthEstimate reference;
    int64_t reference_peak_kb = 0;
    std::map<std::string, int64_t> reference_peak_bytes;
    if (reference_estimator != nullptr) {
      if (options.warmup) reference_estimator->Estimate(scene.reference, scene.sources, 7.0, 14.0);
      ResetPeakMemory();
      reference = MedianEstimate(*reference_estimator, scene, options.repeats);
      reference_peak_kb = ReadKilobytes("VmHWM");
      reference_peak_bytes = stage_peak_bytes;
    }
    std::map<std::string, double> reference_seconds;
    for (const StageReport& stage : reference.stages) reference_seconds[stage.name] = stage.seconds;
    const auto ratio = [](double value, double base) {
      char text[32];
      if (base > 0)
        std::snprintf(text, sizeof(text), "%.2f", value / base);
      else
        std::snprintf(text, sizeof(text), "-");
      return std::string(text);
    };

    std::ostringstream table;
    table << "\n### " << width << "x" << height << " (" << options.num_views << " views, " << options.num_depth_planes
          << " planes, " << options.num_iterations << " iterations, output " << estimate.width << "x" << estimate.height
          << ")\n\nReference: the tensor path without the CPU kernels, in tiles of 2^18 points ("
          << (reference_estimator ? "run" : "not run") << " in the same process); ratio = this code / reference.\n\n"
          << "| stage | seconds | reference s | ratio | peak heap in use (MB) | reference MB | ratio | GMAC | GFLOP/s "
             "| % of matmul peak |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    double total_seconds = 0, total_macs = 0;
    char line[512];
    for (const StageReport& stage : estimate.stages) {
      const double gflops = 2.0 * stage.macs / stage.seconds / 1e9;
      const double heap_mb = estimate_peak_bytes.count(stage.name) ? estimate_peak_bytes.at(stage.name) / 1048576.0 : 0;
      const double reference_mb = reference_peak_bytes[stage.name] / 1048576.0;
      std::snprintf(line, sizeof(line), "| %s | %.2f | %.2f | %s | %.0f | %.0f | %s | %.2f | %.1f | %.0f%% |\n",
                    stage.name.c_str(), stage.seconds, reference_seconds[stage.name],
                    ratio(stage.seconds, reference_seconds[stage.name]).c_str(), heap_mb, reference_mb,
                    ratio(heap_mb, reference_mb).c_str(), stage.macs / 1e9, gflops, 100.0 * gflops / peak.gflops);
      table << line;
      total_seconds += stage.seconds;
      total_macs += stage.macs;
    }
    const double gflops = 2.0 * total_macs / total_seconds / 1e9;
    double reference_total = 0;
    for (const StageReport& stage : reference.stages) reference_total += stage.seconds;
    std::snprintf(line, sizeof(line),
                  "| **network** (peak RSS) | **%.2f** | **%.2f** | **%s** | **%.0f** | **%.0f** | **%s** | **%.2f** | "
                  "**%.1f** | **%.0f%%** |\n",
                  total_seconds, reference_total, ratio(total_seconds, reference_total).c_str(), whole_peak_kb / 1024.0,
                  reference_peak_kb / 1024.0, ratio(whole_peak_kb, reference_peak_kb).c_str(), total_macs / 1e9, gflops,
                  100.0 * gflops / peak.gflops);
    table << line;
    std::snprintf(
        line, sizeof(line),
        "\nWhole Estimate call (preparation included): %.2f s; peak RSS %.0f MB. Reference: %.2f s, ratio %s.\n",
        estimate.seconds, whole_peak_kb / 1024.0, reference.seconds,
        ratio(estimate.seconds, reference.seconds).c_str());
    table << line << cold;
    const int downscale = CoarseDownscale(NetworkImageSize(width, height, -1), options.coarse_max_image_size);
    if (downscale > 1) {
      // Same scene, same process: the coarse stage on the full image, as the authors run it.
      if (options.warmup) full_coarse_estimator->Estimate(scene.reference, scene.sources, 7.0, 14.0);
      ResetPeakMemory();
      const DepthEstimate full = full_coarse_estimator->Estimate(scene.reference, scene.sources, 7.0, 14.0);
      const int64_t full_peak_kb = ReadKilobytes("VmHWM");
      std::snprintf(line, sizeof(line),
                    "\nCoarse stage on images decimated by %d (limit %d px): %.2f s, peak RSS %.0f MB. With the coarse "
                    "stage on the full image: %.2f s, %.0f MB. Ratio limited / full: %.2f x the time, %.2f x the "
                    "peak RSS (a high-water mark of the process).\n",
                    downscale, options.coarse_max_image_size, estimate.seconds, whole_peak_kb / 1024.0, full.seconds,
                    full_peak_kb / 1024.0, estimate.seconds / full.seconds,
                    static_cast<double>(whole_peak_kb) / std::max<int64_t>(1, full_peak_kb));
      table << line;
    }
    if (plain_estimator != nullptr) {
      // Same scene, same process: every source in the variance.
      if (options.warmup) plain_estimator->Estimate(scene.reference, scene.sources, 7.0, 14.0);
      // The heap in use, not the resident size: jemalloc keeps the pages of the runs before resident.
      const DepthEstimate plain = plain_estimator->Estimate(scene.reference, scene.sources, 7.0, 14.0);
      const auto peak_of = [](const std::map<std::string, int64_t>& peaks) {
        int64_t peak = 0;
        for (const auto& [stage, bytes] : peaks) peak = std::max(peak, bytes);
        return peak;
      };
      const int64_t dropping_heap = peak_of(estimate_peak_bytes), plain_heap = peak_of(stage_peak_bytes);
      std::snprintf(line, sizeof(line),
                    "\nThe %d worst-matching source(s) left out per sample: %.2f s, peak heap in use %.0f MB. With "
                    "every source (plain variance): %.2f s, %.0f MB. Ratio left out / plain: "
                    "%.2f x the time, %.2f x the peak heap.\n",
                    drop_worst_sources, estimate.seconds, dropping_heap / 1048576.0, plain.seconds,
                    plain_heap / 1048576.0, estimate.seconds / plain.seconds,
                    static_cast<double>(dropping_heap) / std::max<int64_t>(1, plain_heap));
      table << line;
    }
    if (options.classical_stages) table << ClassicalStageTimes(scene, options);
    std::cout << table.str() << std::flush;
    report << table.str();
  }
  if (!options.markdown_path.empty()) {
    std::ofstream out(options.markdown_path);
    out << report.str();
    if (!out) throw std::runtime_error(options.markdown_path + ": cannot write");
  }
  return report.str();
}

}  // namespace mvs
