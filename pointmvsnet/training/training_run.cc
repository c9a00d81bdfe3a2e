// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/training_run.h"

#include "colmap_plugin/formats/option_values.h"
#include "colmap_plugin/formats/workspace.h"
#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/synthetic/scene_generator.h"
#include "pointmvsnet/training/depth_accuracy.h"
#include "pointmvsnet/training/photometric_augmentation.h"
#include "pointmvsnet/training/real_scenes.h"
#include "pointmvsnet/training/sample_scaling.h"
#include "pointmvsnet/training/training_log.h"
#include "pointmvsnet/training/workspace_samples.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace mvs {

TrainingRunPaths RunPaths(const TrainingRunOptions& options) {
  TrainingRunPaths paths;
  paths.checkpoint = options.output_path + "/checkpoint.pmvs";
  paths.weights = options.output_path + "/point_mvsnet.weights";
  paths.info = options.output_path + "/point_mvsnet.weights.txt";
  paths.log = options.output_path + "/training_log.csv";
  paths.real_validation_log = options.output_path + "/real_validation.csv";
  paths.curve = options.curve_path.empty() ? options.output_path + "/training_curve.png" : options.curve_path;
  return paths;
}

double TrimTrainingLog(const std::string& path, int64_t step) {
  if (!std::filesystem::exists(path)) return 0;
  const std::vector<TrainingLogRow> rows = ReadTrainingLog(path);
  const std::string temp = path + ".trim";
  std::filesystem::remove(temp);
  double hours = 0;
  for (const TrainingLogRow& row : rows) {
    if (row.step > step) continue;
    AppendTrainingLog(temp, row);
    hours = std::max(hours, row.hours);
  }
  if (std::filesystem::exists(temp))
    std::filesystem::rename(temp, path);
  else
    std::filesystem::remove(path);
  return hours;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::atomic<bool> stop_requested{false};
void RequestStop(int) { stop_requested = true; }

// SIGINT and SIGTERM request a stop while a run lives; the handlers before it come back after it.
class StopOnSignals {
 public:
  StopOnSignals() {
    stop_requested = false;
    previous_interrupt_ = std::signal(SIGINT, RequestStop);
    previous_terminate_ = std::signal(SIGTERM, RequestStop);
  }
  ~StopOnSignals() {
    std::signal(SIGINT, previous_interrupt_ == SIG_ERR ? SIG_DFL : previous_interrupt_);
    std::signal(SIGTERM, previous_terminate_ == SIG_ERR ? SIG_DFL : previous_terminate_);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  void (*previous_interrupt_)(int) = SIG_DFL;
  void (*previous_terminate_)(int) = SIG_DFL;
};

// Mean of the losses (and time) since the last report, per stage (coarse, flow_1, flow_2, flow_3).
struct RunningLosses {
  static constexpr int kStages = 4;
  int count = 0;
  double total = 0, seconds = 0, data_seconds = 0;
  double stage_sum[kStages] = {0, 0, 0, 0};
  int stage_count[kStages] = {0, 0, 0, 0};
  void Add(const TrainingLosses& losses, double step_seconds, double sample_seconds) {
    ++count;
    total += losses.total;
    for (size_t s = 0; s < losses.stages.size() && s < kStages; ++s) {
      stage_sum[s] += losses.stages[s];
      ++stage_count[s];
    }
    seconds += step_seconds;
    data_seconds += sample_seconds;
  }
  double Stage(int s) const { return stage_count[s] ? stage_sum[s] / stage_count[s] : kNaN; }
  void Fill(TrainingLogRow* row) const {
    row->loss = total / count;
    row->loss_coarse = Stage(0);
    row->loss_flow1 = Stage(1);
    row->loss_flow2 = Stage(2);
    row->loss_flow3 = Stage(3);
  }
};

// " (coarse 1.2345, flow 2.3456 / 3.4567)": the stages that ran.
std::string StageText(const TrainingLogRow& row) {
  char text[128];
  std::snprintf(text, sizeof(text), "coarse %.4f", row.loss_coarse);
  std::string out = text;
  const double flows[] = {row.loss_flow1, row.loss_flow2, row.loss_flow3};
  bool first = true;
  for (double flow : flows) {
    if (std::isnan(flow)) continue;
    std::snprintf(text, sizeof(text), "%s%.4f", first ? ", flow " : " / ", flow);
    out += text;
    first = false;
  }
  return out;
}

// Depth accuracy of the current weights on `samples` (inference-mode normalisation), with the flow iterations
// that training runs now (none in the coarse-only phase).
DepthMetrics MeasureAccuracy(const std::string& weights_path, const NetworkConfig& network, bool coarse_only,
                             int num_threads, bool use_cuda, const std::vector<TrainingSample>& samples) {
  DepthEstimatorOptions options;
  options.network = network;
  if (coarse_only) {
    options.network.flow_scales.clear();
    options.network.flow_step_fractions.clear();
  }
  options.num_threads = num_threads;
  options.use_cuda = use_cuda;
  const std::unique_ptr<DepthEstimator> estimator = DepthEstimator::Create(options, weights_path);
  DepthAccuracyMeter meter;
  for (const TrainingSample& sample : samples) {
    const DepthEstimate estimate =
        estimator->Estimate(sample.reference, sample.sources, sample.depth_min, sample.depth_max);
    meter.Add(estimate.width, estimate.height, estimate.depth, sample.depth, sample.depth_min, sample.depth_max);
  }
  return meter.Metrics();
}

void FillAccuracy(const DepthMetrics& metrics, TrainingLogRow* row) {
  row->range_error = metrics.mean_range_error;
  row->within_0_5 = metrics.accurate_fraction_relative.at(0);
  row->within_1 = metrics.accurate_fraction_relative.at(1);
  row->within_2 = metrics.accurate_fraction_relative.at(2);
}

// The real multi-view validation of the weights just saved (the schedule of inference: the three iterations of
// patch_match_stereo's defaults), as evaluate_network scores real views: relative error thresholds, abs rel.
void ValidateOnRealViews(const TrainingRunPaths& paths, const Trainer& trainer, const TrainingRunOptions& o,
                         double hours, bool use_cuda, const std::vector<TrainingSample>& views) {
  const auto start = std::chrono::steady_clock::now();
  DepthEstimatorOptions options;
  options.network = NetworkConfig();  // patch_match_stereo's defaults: D = 96, three iterations
  options.coarse_max_image_size = kDefaultCoarseMaxImageSize;
  options.num_threads = o.num_threads;
  options.use_cuda = use_cuda;
  const std::unique_ptr<DepthEstimator> estimator = DepthEstimator::Create(options, paths.weights);
  DepthAccuracyMeter meter({0.01, 0.02, 0.05, 0.1});
  for (const TrainingSample& view : views) {
    const DepthEstimate estimate = estimator->Estimate(view.reference, view.sources, view.depth_min, view.depth_max);
    meter.Add(estimate.width, estimate.height, estimate.depth, view.depth, view.depth_min, view.depth_max);
  }
  const DepthMetrics metrics = meter.Metrics();
  const std::string& path = paths.real_validation_log;
  const bool fresh = !std::filesystem::exists(path);
  std::ofstream out(path, std::ios::app);
  if (fresh) out << "step,epoch,hours,views,abs_rel,within_1pct,within_2pct,within_5pct,within_10pct\n";
  char line[256];
  std::snprintf(line, sizeof(line), "%lld,%d,%.4f,%zu,%.5f,%.5f,%.5f,%.5f,%.5f\n",
                static_cast<long long>(trainer.step()), trainer.epoch(), hours, views.size(),
                metrics.mean_relative_error, metrics.accurate_fraction_relative[0],
                metrics.accurate_fraction_relative[1], metrics.accurate_fraction_relative[2],
                metrics.accurate_fraction_relative[3]);
  out << line;
  if (!out) throw std::runtime_error(path + ": cannot write");
  std::printf(
      "Real validation (step %lld, %zu views): abs rel %.4f, within 1%% / 2%% / 5%% / 10%%: %.3f / %.3f / "
      "%.3f / %.3f in %.1fs\n",
      static_cast<long long>(trainer.step()), views.size(), metrics.mean_relative_error,
      metrics.accurate_fraction_relative[0], metrics.accurate_fraction_relative[1],
      metrics.accurate_fraction_relative[2], metrics.accurate_fraction_relative[3],
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  if (!o.workspace_data_path.empty() && o.workspace_labels == "none") {  // the photometric self-supervision
    // Whether the self-supervision prefers the truth on these views (at training's size and schedule).
    double prediction = 0, truth = 0;
    int truth_lower = 0;
    for (const TrainingSample& view : views) {
      const PhotometricCheck check = trainer.CheckPhotometricLoss(view);
      prediction += check.at_prediction / views.size();
      truth += check.at_truth / views.size();
      truth_lower += check.at_truth < check.at_prediction;
    }
    std::printf(
        "Photometric loss on the real validation (the last stage): the network's depth %.4f, the ground "
        "truth in its place %.4f; the truth scores lower on %d of %zu views\n",
        prediction, truth, truth_lower, views.size());
  }
  std::fflush(stdout);
}

TrainerOptions TrainerOptionsOf(const TrainingRunOptions& o) {
  TrainerOptions options;
  options.network = o.Network();
  options.learning_rate = o.learning_rate;
  options.learning_rate_decay = o.learning_rate_decay;
  options.decay_every_epochs = o.decay_every_epochs;
  options.weight_decay = o.weight_decay;
  options.batch_norm_momentum = o.batch_norm_momentum;
  options.freeze_batch_norm = o.freeze_batch_norm;
  if (!o.workspace_data_path.empty() && o.workspace_labels == "none") options.unlabelled_loss = "photometric";
  options.photometric_smoothness_weight = o.photometric_smoothness;
  options.coarse_only_epochs = o.coarse_only_epochs;
  options.seed = o.seed;
  options.num_threads = o.num_threads;
  options.device = o.device;
  return options;
}

TrainingDataOptions SyntheticDataOf(const TrainingRunOptions& o) {
  TrainingDataOptions data;
  data.width = o.image_width;
  data.height = o.image_height;
  data.num_views = o.num_views;
  data.min_num_views = o.min_num_views;
  data.min_ring_views = o.min_ring_views;
  data.max_far_stretch = o.max_far_stretch;
  data.min_near_stretch = o.min_near_stretch;
  data.ground_truth_seen_only = o.ground_truth_seen_only;
  data.samples_per_scene = o.samples_per_scene;
  data.texture_dirs = o.texture_dirs;
  data.kinds = SceneKinds();
  return data;
}

// The training samples of the steps: synthetic scenes rendered in memory, and real samples (every frame of every
// real scene that a source sees, drawn at random with replacement) on the steps that train on real data; each
// augmented photometrically when asked. A sample is a function of its step, so a resumed run draws the same.
class TrainingSamples {
 public:
  TrainingSamples(const TrainingRunOptions& o, const TrainingDataOptions& data,
                  std::shared_ptr<const TextureLibrary> library)
      : o_(o), synthetic_(data, DataSplit::kTrain, o.seed, std::move(library)) {
    real_options_.max_image_size = o.real_max_image_size;
    real_options_.max_sources = o.real_max_sources;
    real_options_.ground_truth_seen_only = o.ground_truth_seen_only;
    if (!o.real_data_path.empty() && o.real_fraction > 0) {
      std::stringstream folders(o.real_data_path);
      std::string folder;
      while (std::getline(folders, folder, ',')) {
        if (folder.empty()) continue;
        std::vector<RealScene> scenes = ReadRealScenes(folder);
        real_scenes_.insert(real_scenes_.end(), std::make_move_iterator(scenes.begin()),
                            std::make_move_iterator(scenes.end()));
      }
      real_views_ = ListRealViews(real_scenes_, real_options_);
      if (real_views_.empty()) throw std::runtime_error(o.real_data_path + ": no real view with a source");
      size_t frames = 0;
      for (const RealScene& scene : real_scenes_) frames += scene.frames.size();
      std::printf("Real training data: %zu scenes, %zu frames, %zu reference views (%s)\n", real_scenes_.size(), frames,
                  real_views_.size(), o.real_data_path.c_str());
    }
    if (!o.workspace_data_path.empty() && o.workspace_fraction > 0) {
      WorkspaceSampleOptions options;
      options.plan.max_sources = o.workspace_max_sources;
      options.labels = o.workspace_labels == "none" ? WorkspaceLabels::kNone : WorkspaceLabels::kGeometric;
      std::stringstream folders(o.workspace_data_path);
      std::string folder;
      size_t views = 0;
      while (std::getline(folders, folder, ',')) {
        if (folder.empty()) continue;
        workspaces_.push_back(std::make_unique<WorkspaceSamples>(folder, options));
        for (size_t i = 0; i < workspaces_.back()->size(); ++i)
          workspace_views_.emplace_back(workspaces_.size() - 1, i);
        views += workspaces_.back()->size();
      }
      if (workspace_views_.empty()) throw std::runtime_error(o.workspace_data_path + ": no workspace listed");
      std::printf("Self-training data: %zu workspaces, %zu views %s (%s)\n", workspaces_.size(), views,
                  o.workspace_labels == "none" ? "without labels (photometric self-supervision)"
                                               : "with geometric depth maps as labels",
                  o.workspace_data_path.c_str());
    }
    augmentation_.Check();
  }

  const TrainingDataOptions& synthetic_options() const { return synthetic_.options(); }

  // Sample `b` of the batch of `step`: real or synthetic by a draw of the step.
  TrainingSample Sample(int64_t step, int b) {
    const int64_t index = step * o_.batch_size + b;
    Random draw(MixSeed(o_.seed, 0x5EA1 + 104729 * static_cast<uint64_t>(index)));
    if (!workspace_views_.empty()) {
      Random workspace_draw(MixSeed(o_.seed, 0x3053 + 15485863 * static_cast<uint64_t>(index)));
      if (workspace_draw.Bernoulli(o_.workspace_fraction)) {
        const auto [w, i] =
            workspace_views_[workspace_draw.UniformInt(0, static_cast<int>(workspace_views_.size()) - 1)];
        TrainingSample sample = workspaces_[w]->Load(i);
        ScaleSampleToNetworkSize(&sample, o_.workspace_max_image_size);
        if (!sample.depth.empty()) Augment(&sample, index);  // the photometric loss compares the views' brightness
        return sample;
      }
    }
    if (!real_views_.empty() && draw.Bernoulli(o_.real_fraction)) {
      const RealViewRef view = real_views_[draw.UniformInt(0, static_cast<int>(real_views_.size()) - 1)];
      RealSampleOptions options = real_options_;
      options.range = synthetic_.options().DrawDepthRange(&draw);
      TrainingSample sample = LoadRealSample(real_scenes_[view.scene], view.reference, options);
      Augment(&sample, index);
      return sample;
    }
    TrainingSample sample = synthetic_.Sample(index);
    Augment(&sample, index);
    return sample;
  }

 private:
  void Augment(TrainingSample* sample, int64_t index) const {
    if (!o_.augment) return;
    Random random(MixSeed(o_.seed, 0xA06 + 7919 * static_cast<uint64_t>(index)));
    sample->reference.image = AugmentPhotometrically(sample->reference.image, augmentation_, &random);
    for (InputView& source : sample->sources)
      source.image = AugmentPhotometrically(source.image, augmentation_, &random);
  }

  const TrainingRunOptions& o_;
  std::vector<std::unique_ptr<WorkspaceSamples>> workspaces_;
  std::vector<std::pair<size_t, size_t>> workspace_views_;  // (workspace, sample)
  TrainingSampleGenerator synthetic_;
  std::vector<RealScene> real_scenes_;
  std::vector<RealViewRef> real_views_;
  RealSampleOptions real_options_;
  PhotometricAugmentationOptions augmentation_;
};

// Real multi-view validation: views spread evenly over the list, unaugmented, COLMAP's fixed range stretch.
std::vector<TrainingSample> RealValidationViews(const TrainingRunOptions& o) {
  std::vector<TrainingSample> real_validation;
  if (o.real_validation_path.empty() || o.real_validation_views <= 0) return real_validation;
  const std::vector<RealScene> scenes = ReadRealScenes(o.real_validation_path);
  RealSampleOptions options;
  options.max_image_size = o.real_validation_max_image_size;
  const std::vector<RealViewRef> all = ListRealViews(scenes, options, 3);
  if (all.empty()) throw std::runtime_error(o.real_validation_path + ": no scene of 3 or more frames");
  const std::vector<RealViewRef> views = SpreadViews(all, o.real_validation_views);
  const int count = static_cast<int>(views.size());
  for (const RealViewRef& view : views) {
    TrainingSample sample = LoadRealSample(scenes[view.scene], view.reference, options);
    if (o.real_validation_register_poses)
      RegisterSourcePoses(&sample, scenes[view.scene].frames[view.reference].image_path);
    real_validation.push_back(std::move(sample));
  }
  std::printf("Real validation: %d views of %s (scenes of 3+ frames), source poses %s\n", count,
              o.real_validation_path.c_str(),
              o.real_validation_register_poses ? "registered to the images" : "as given");
  return real_validation;
}

// The synthetic validation samples: held-out scenes and photos.
std::vector<TrainingSample> SyntheticValidationSamples(const TrainingRunOptions& o, const TrainingDataOptions& data,
                                                       std::shared_ptr<const TextureLibrary> library) {
  std::vector<TrainingSample> validation;
  if (o.validation_samples <= 0) return validation;
  TrainingDataOptions validation_options = data;
  validation_options.samples_per_scene = 2;
  // A fixed view count (the smallest trained) and the full rings, so that validation rows stay comparable
  // along the run whatever the training data varies.
  if (data.min_num_views > 0) validation_options.num_views = data.min_num_views;
  validation_options.min_num_views = 0;
  validation_options.min_ring_views = 0;
  validation_options.max_far_stretch = TrainingDataOptions().max_far_stretch;
  validation_options.min_near_stretch = TrainingDataOptions().min_near_stretch;
  validation_options.ground_truth_seen_only = false;  // scored on all pixels, as evaluate_network's main table
  TrainingSampleGenerator validation_data(validation_options, DataSplit::kValidation, o.validation_seed,
                                          std::move(library));
  for (int i = 0; i < o.validation_samples; ++i) validation.push_back(validation_data.Sample(i));
  std::printf("Rendered %d validation samples (held-out scenes and photos)\n", o.validation_samples);
  return validation;
}

}  // namespace

TrainingRunResult RunTraining(const TrainingRunOptions& o) {
  o.Check();

  std::filesystem::create_directories(o.output_path);
  const TrainingRunPaths paths = RunPaths(o);

  const TrainerOptions trainer_options = TrainerOptionsOf(o);
  Trainer trainer(trainer_options);
  const bool on_cuda = trainer.device() == "cuda";
  std::printf("Training on the %s\n", on_cuda ? "CUDA device" : "CPU");

  TrainingRunResult result;
  double hours_before = 0;
  if (o.resume && std::filesystem::exists(paths.checkpoint)) {
    trainer.LoadCheckpoint(paths.checkpoint);
    hours_before = TrimTrainingLog(paths.log, trainer.step());
    result.resumed = true;
    std::printf("Resuming from %s at step %lld (epoch %d, %.2f h trained)\n", paths.checkpoint.c_str(),
                static_cast<long long>(trainer.step()), trainer.epoch(), hours_before);
  } else {
    if (std::filesystem::exists(paths.log)) std::filesystem::remove(paths.log);  // a fresh run, a fresh log
    if (!o.init_weights.empty() && o.init_weights_matching_only) {
      const std::vector<std::string> left_out = trainer.LoadMatchingWeights(o.init_weights);
      std::printf("Starting from the weights %s where they fit; %zu left out (initialised):\n", o.init_weights.c_str(),
                  left_out.size());
      for (const std::string& line : left_out) std::printf("  %s\n", line.c_str());
    } else if (!o.init_weights.empty()) {
      trainer.LoadWeights(o.init_weights);
      std::printf("Starting from the weights %s\n", o.init_weights.c_str());
    }
  }

  const TrainingDataOptions data = SyntheticDataOf(o);
  const auto library = std::make_shared<const TextureLibrary>(TextureDirsFromList(o.texture_dirs));
  TrainingSamples training_samples(o, data, library);
  const std::vector<TrainingSample> real_validation = RealValidationViews(o);
  const std::vector<TrainingSample> validation = SyntheticValidationSamples(o, data, library);

  const StopOnSignals stop_on_signals;
  const int64_t last_step = static_cast<int64_t>(o.epochs) * o.steps_per_epoch;
  const auto session_start = std::chrono::steady_clock::now();
  auto hours_now = [&] {
    return hours_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count() / 3600;
  };
  auto last_checkpoint = std::chrono::steady_clock::now();
  int64_t checkpoint_step = trainer.step();

  auto save = [&](const char* why) {
    trainer.SaveCheckpoint(paths.checkpoint);
    trainer.SaveWeights(paths.weights);
    std::ostringstream info;
    info << "Point-MVSNet weights trained here by `colmap_pointmvsnet train` (docs/training.md)\n"
         << "step=" << trainer.step() << "\nepoch=" << trainer.epoch() << "\nhours=" << hours_now() << "\n"
         << "steps_per_epoch=" << o.steps_per_epoch << "\nbatch_size=" << o.batch_size
         << "\nlearning_rate=" << trainer.learning_rate() << "\nnum_depth_planes=" << o.num_depth_planes
         << "\ndrop_worst_sources=" << o.drop_worst_sources << "\nnormalization=" << o.normalization
         << "\ncoarse_cost=" << o.coarse_cost << "\ncorrelation_groups=" << o.correlation_groups
         << "\nbatch_norm_momentum=" << o.batch_norm_momentum << "\ncoarse_only_epochs=" << o.coarse_only_epochs
         << "\ntrained_flow_scales=" << o.flow_scales << "\ntrained_flow_step_fractions=" << o.flow_step_fractions
         << "\n"
         << TrainingDataDescription(o, training_samples.synthetic_options());
    WriteFileAtomically(paths.info, info.str());
    if (std::filesystem::exists(paths.log)) PlotTrainingCurve(ReadTrainingLog(paths.log), paths.curve);
    last_checkpoint = std::chrono::steady_clock::now();
    checkpoint_step = trainer.step();
    std::printf("Checkpoint (%s) at step %lld: %s, %s\n", why, static_cast<long long>(trainer.step()),
                paths.checkpoint.c_str(), paths.weights.c_str());
    std::fflush(stdout);
  };

  auto validate = [&] {
    if (validation.empty()) {
      if (!real_validation.empty()) {
        trainer.SaveWeights(paths.weights);
        ValidateOnRealViews(paths, trainer, o, hours_now(), on_cuda, real_validation);
      }
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    TrainingLogRow row;
    row.phase = "validation";
    row.step = trainer.step();
    row.epoch = trainer.epoch();
    row.learning_rate = trainer.learning_rate();
    RunningLosses sum;
    for (const TrainingSample& sample : validation) sum.Add(trainer.Evaluate({sample}), 0, 0);
    sum.Fill(&row);
    trainer.SaveWeights(paths.weights);
    const bool coarse_only = trainer.epoch() < o.coarse_only_epochs;
    FillAccuracy(
        MeasureAccuracy(paths.weights, trainer_options.network, coarse_only, o.num_threads, on_cuda, validation), &row);
    row.hours = hours_now();
    AppendTrainingLog(paths.log, row);
    if (!real_validation.empty()) ValidateOnRealViews(paths, trainer, o, row.hours, on_cuda, real_validation);
    std::printf(
        "Validation after epoch %d (step %lld, %zu samples): loss %.4f (%s), "
        "range error %.4f, within 0.5%% / 1%% / 2%%: %.3f / %.3f / %.3f [%s] in %.1fs\n",
        trainer.epoch(), static_cast<long long>(row.step), validation.size(), row.loss, StageText(row).c_str(),
        row.range_error, row.within_0_5, row.within_1, row.within_2, coarse_only ? "coarse" : "final stage",
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    std::fflush(stdout);
  };

  std::printf("%s to step %lld (%d epochs x %d steps, batch %d, %dx%d, %d views, D=%d, lr %g), step %lld now\n",
              o.statistics_only ? "Batch-norm statistics only (no parameter changes)" : "Training",
              static_cast<long long>(last_step), o.epochs, o.steps_per_epoch, o.batch_size, o.image_width,
              o.image_height, o.num_views, o.num_depth_planes, trainer.learning_rate(),
              static_cast<long long>(trainer.step()));
  std::fflush(stdout);
  // The starting weights' real validation, so that the curve of real_validation.csv has its origin.
  if (!real_validation.empty() && !std::filesystem::exists(paths.real_validation_log)) {
    trainer.SaveWeights(paths.weights);
    ValidateOnRealViews(paths, trainer, o, hours_now(), on_cuda, real_validation);
  }
  RunningLosses running;
  int steps_this_run = 0;
  std::vector<TrainingSample> batch;
  while (trainer.step() < last_step && !stop_requested && (o.max_steps < 0 || steps_this_run < o.max_steps)) {
    const int epoch = static_cast<int>(trainer.step() / o.steps_per_epoch);
    if (epoch != trainer.epoch()) trainer.SetEpoch(epoch);
    const auto data_start = std::chrono::steady_clock::now();
    batch.clear();
    for (int b = 0; b < o.batch_size; ++b) batch.push_back(training_samples.Sample(trainer.step(), b));
    const auto step_start = std::chrono::steady_clock::now();
    const TrainingLosses losses = o.statistics_only ? trainer.UpdateStatistics(batch) : trainer.Step(batch);
    const auto step_end = std::chrono::steady_clock::now();
    running.Add(losses, std::chrono::duration<double>(step_end - step_start).count(),
                std::chrono::duration<double>(step_start - data_start).count());
    ++steps_this_run;
    const int64_t step = trainer.step();

    if (step % o.progress_every == 0) {
      TrainingLogRow row;
      row.phase = "train";
      row.step = step;
      row.epoch = trainer.epoch();
      row.learning_rate = trainer.learning_rate();
      row.seconds_per_step = (running.seconds + running.data_seconds) / running.count;
      running.Fill(&row);
      // Accuracy of the current weights on this step's first sample (a noisy but honest figure).
      if (!batch.front().depth.empty()) {  // an unlabelled sample has no accuracy to show (NaN in the log)
        trainer.SaveWeights(paths.weights + ".progress");
        FillAccuracy(MeasureAccuracy(paths.weights + ".progress", trainer_options.network, epoch < o.coarse_only_epochs,
                                     o.num_threads, on_cuda, {batch.front()}),
                     &row);
        std::filesystem::remove(paths.weights + ".progress");
      } else {
        row.range_error = row.within_0_5 = row.within_1 = row.within_2 = std::nan("");
      }
      row.hours = hours_now();
      AppendTrainingLog(paths.log, row);
      std::printf(
          "Step %lld / %lld (epoch %d, lr %.3g): loss %.4f (%s), "
          "within 0.5%% / 1%% / 2%%: %.3f / %.3f / %.3f, %.2fs a step + %.2fs data\n",
          static_cast<long long>(step), static_cast<long long>(last_step), trainer.epoch(), row.learning_rate, row.loss,
          StageText(row).c_str(), row.within_0_5, row.within_1, row.within_2, running.seconds / running.count,
          running.data_seconds / running.count);
      std::fflush(stdout);
      running = RunningLosses();
    }
    if (step % o.steps_per_epoch == 0) {
      validate();
      save("end of epoch");
    } else if (step - checkpoint_step >= o.checkpoint_every_steps ||
               std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count() >=
                   60 * o.checkpoint_every_minutes) {
      save("periodic");
    }
  }
  result.stopped = stop_requested;
  if (trainer.step() != checkpoint_step) save(result.stopped ? "stopped" : "end of run");
  result.step = trainer.step();
  result.steps_this_run = steps_this_run;
  result.hours = hours_now();
  return result;
}

}  // namespace mvs
