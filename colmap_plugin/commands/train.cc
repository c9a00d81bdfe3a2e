// colmap_pointmvsnet train: trains Point-MVSNet on synthetic scenes rendered in memory (spec section 4: L1 per
// stage divided by its depth step, RMSprop, step decay, coarse-only epochs first, then end to end), with
// progress, a CSV log, atomic checkpoints (weights + optimiser state) that a later run resumes, a validation
// pass per epoch on held-out scenes and the training curve as a PNG.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/workspace.h"
#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/synthetic/scene_generator.h"
#include "pointmvsnet/training/depth_accuracy.h"
#include "pointmvsnet/training/photometric_augmentation.h"
#include "pointmvsnet/training/real_scenes.h"
#include "pointmvsnet/training/trainer.h"
#include "pointmvsnet/training/training_data.h"
#include "pointmvsnet/training/training_log.h"

#include <atomic>
#include <cmath>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "train Point-MVSNet on synthetic scenes and real photographs with ground truth (checkpoints, resume, synthetic "
    "and real validation per epoch, CSV log, curve PNG)";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::atomic<bool> stop_requested{false};
void RequestStop(int) { stop_requested = true; }

std::string Text(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

struct TrainCommandOptions {
  std::string output_path;
  int image_width = 192;  // defaults: the settings of the shipped run (docs/training.md)
  int image_height = 128;
  int num_views = 3;
  int min_num_views = 0;  // > 0: views per sample drawn in [min_num_views, num_views]
  int min_ring_views = 0;  // > 0: cameras of an object ring drawn in [min_ring_views, 49]
  double max_far_stretch = TrainingDataOptions().max_far_stretch;    // > 1.25: far bound x a draw in [1.25, max]
  double min_near_stretch = TrainingDataOptions().min_near_stretch;  // < 0.75: near bound x a draw in [min, 0.75]
  bool ground_truth_seen_only = false;  // the loss counts only pixels a source sees
  int num_depth_planes = 48;
  int drop_worst_sources = 0;  // NetworkConfig::drop_worst_sources
  // PointFlow iterations trained end to end; default: the paper's training schedule (TrainingNetworkConfig).
  std::string flow_scales = "0.125,0.25";
  std::string flow_step_fractions = "0.75,0.375";
  int batch_size = 1;
  int steps_per_epoch = 200;
  int epochs = 40;
  int coarse_only_epochs = 3;
  double learning_rate = 5e-4;
  double learning_rate_decay = 0.9;
  int decay_every_epochs = 2;
  double weight_decay = 1e-3;
  double batch_norm_momentum = TrainerOptions().batch_norm_momentum;
  std::string normalization = "batch_norm";
  uint64_t seed = 1;
  int samples_per_scene = 6;
  std::string texture_dirs;
  int progress_every = 10;
  int checkpoint_every_steps = 50;
  double checkpoint_every_minutes = 5.0;
  int validation_samples = 12;
  uint64_t validation_seed = 1;
  bool resume = true;
  std::string init_weights;
  int max_steps = -1;
  int num_threads = 1;
  std::string device = "auto";  // TrainerOptions::device
  std::string curve_path;  // empty: <output_path>/training_curve.png
  // Real photographs with ground truth (real_scenes.h), comma-separated folders; empty: synthetic only.
  std::string real_data_path;
  double real_fraction = 0.5;      // share of the steps that train on a real sample
  int real_max_image_size = 320;   // longest side of the real samples
  int real_max_sources = 4;
  bool augment = true;             // per-view photometric augmentation of every training sample
  // Real multi-view validation (TUM scenes of 3+ frames; never trained on), scored after every epoch.
  std::string real_validation_path;
  int real_validation_views = 16;
  int real_validation_max_image_size = 640;
  // The sources of each real validation view registered to its images first (RegisterSourcePoses).
  bool real_validation_register_poses = true;

  void Check() const {
    auto fail = [](const std::string& message) { throw std::invalid_argument("train: " + message); };
    if (output_path.empty()) fail("--output_path is empty");
    if (image_width < 64 || image_height < 64 || image_width % 8 || image_height % 8)
      fail("--Train.image_width and --Train.image_height must be multiples of 8, >= 64");
    if (num_views < 2) fail("--Train.num_views must be >= 2");
    if (min_num_views != 0 && (min_num_views < 2 || min_num_views > num_views))
      fail("--Train.min_num_views must be 0 or in [2, --Train.num_views]");
    if (min_num_views != 0 && min_num_views != num_views && batch_size > 1)
      fail("--Train.min_num_views: a varying view count needs --Train.batch_size 1 (samples of a batch share N)");
    if (batch_size < 1) fail("--Train.batch_size must be >= 1");
    if (steps_per_epoch < 1 || epochs < 1) fail("--Train.steps_per_epoch and --Train.epochs must be >= 1");
    if (progress_every < 1 || checkpoint_every_steps < 1) fail("--Train.progress_every and checkpoint_every_steps must be >= 1");
    if (!(checkpoint_every_minutes > 0)) fail("--Train.checkpoint_every_minutes must be > 0");
    if (validation_samples < 0) fail("--Train.validation_samples must be >= 0");
    if (normalization != "batch_norm" && normalization != "group_norm")
      fail("--Train.normalization must be batch_norm or group_norm");
    if (num_threads < 0) fail("--Train.num_threads must be >= 0");
    if (device != "auto" && device != "cpu" && device != "cuda")
      fail("--Train.device must be auto, cpu or cuda, got '" + device + "'");
    if (drop_worst_sources < 0) fail("--Train.drop_worst_sources must be >= 0");
    if (!(real_fraction >= 0 && real_fraction <= 1)) fail("--Train.real_fraction must be in [0, 1]");
    if (!real_data_path.empty() && real_fraction > 0 && batch_size > 1)
      fail("--Train.real_data_path: real samples need --Train.batch_size 1 (their view counts differ)");
    if (real_max_image_size < 64 || real_validation_max_image_size < 64)
      fail("--Train.real_max_image_size and --Train.real_validation_max_image_size must be >= 64");
    if (real_max_sources < 1) fail("--Train.real_max_sources must be >= 1");
    if (real_validation_views < 0) fail("--Train.real_validation_views must be >= 0");
    const size_t flows = FlowScales().size();
    if (flows < 1 || flows > 3) fail("--Train.flow_scales needs 1 to 3 PointFlow iterations");
    if (FlowStepFractions().size() != flows)
      fail("--Train.flow_step_fractions needs one step per entry of --Train.flow_scales");
  }
  // The schedule's lists as numbers; each throws naming its option on a bad item.
  std::vector<double> FlowScales() const { return ParseNumberList(flow_scales, "train", "--Train.flow_scales"); }
  std::vector<double> FlowStepFractions() const {
    return ParseNumberList(flow_step_fractions, "train", "--Train.flow_step_fractions");
  }
};

struct Paths {
  std::string checkpoint, weights, log, curve, info;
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

NetworkConfig Network(const TrainCommandOptions& options) {
  NetworkConfig network = TrainingNetworkConfig();
  network.num_depth_planes = options.num_depth_planes;
  network.drop_worst_sources = options.drop_worst_sources;
  network.flow_scales = options.FlowScales();
  network.flow_step_fractions = options.FlowStepFractions();
  network.Check();
  network.normalization = options.normalization == "group_norm" ? Normalization::kGroupNorm : Normalization::kBatchNorm;
  return network;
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
    const DepthEstimate estimate = estimator->Estimate(sample.reference, sample.sources, sample.depth_min, sample.depth_max);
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

// Keeps the log rows a checkpoint has seen, so a resumed run does not log steps twice.
double TrimLog(const std::string& path, int64_t step) {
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
  if (std::filesystem::exists(temp)) std::filesystem::rename(temp, path);
  else std::filesystem::remove(path);
  return hours;
}

std::string DataDescription(const TrainCommandOptions& options, const TrainingDataOptions& data) {
  std::ostringstream out;
  out << "data=synthetic scenes rendered in memory (pointmvsnet/training/training_data.h): kinds";
  for (const std::string& kind : data.kinds) out << " " << kind;
  out << "; " << data.width << "x" << data.height << ", ";
  if (data.min_num_views > 0 && data.min_num_views < data.num_views) out << data.min_num_views << "-";
  out << data.num_views << " views";
  if (data.min_ring_views > 0 && data.min_ring_views < data.ring_views)
    out << ", object rings of " << data.min_ring_views << "-" << data.ring_views << " cameras";
  if (data.StretchesDepthRange()) out << ", depth ranges stretched " << data.DepthRangeStretchText();
  if (data.ground_truth_seen_only) out << ", loss on the pixels a source sees";
  out << ", sources by the geometric "
      << "MVSNet score, training photos only, scene seeds of split 'train' base " << options.seed << "\n";
  if (!options.real_data_path.empty() && options.real_fraction > 0)
    out << "real_data=" << options.real_data_path << " (real photographs with ground truth, research use only: see "
        << "the data's README), " << 100 * options.real_fraction << " % of the steps, scaled to "
        << options.real_max_image_size << " px, up to " << options.real_max_sources << " sources\n";
  out << "augment=" << (options.augment ? "per-view exposure, white balance, tone, vignetting, blur, noise, JPEG"
                                        : "none") << "\n";
  return out.str();
}

// The real multi-view validation of the weights just saved (the schedule of inference: the three iterations of
// patch_match_stereo's defaults), as evaluate_network scores real views: relative error thresholds, abs rel.
void ValidateOnRealViews(const Paths& paths, const Trainer& trainer, const TrainCommandOptions& o, double hours,
                         bool use_cuda, const std::vector<TrainingSample>& views) {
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
  const std::string path = o.output_path + "/real_validation.csv";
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
  std::printf("Real validation (step %lld, %zu views): abs rel %.4f, within 1%% / 2%% / 5%% / 10%%: %.3f / %.3f / "
              "%.3f / %.3f in %.1fs\n",
              static_cast<long long>(trainer.step()), views.size(), metrics.mean_relative_error,
              metrics.accurate_fraction_relative[0], metrics.accurate_fraction_relative[1],
              metrics.accurate_fraction_relative[2], metrics.accurate_fraction_relative[3],
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  std::fflush(stdout);
}

int RunTrain(int argc, char** argv) {
  namespace po = boost::program_options;
  TrainCommandOptions o;
  po::options_description options("Options");
  options.add_options()
      ("output_path", po::value<std::string>(&o.output_path)->required(),
       "folder of the checkpoint, the exported weights, the CSV log and the curve")
      ("Train.image_width", po::value<int>(&o.image_width)->default_value(o.image_width), "training image width")
      ("Train.image_height", po::value<int>(&o.image_height)->default_value(o.image_height), "training image height")
      ("Train.num_views", po::value<int>(&o.num_views)->default_value(o.num_views), "views per sample (reference + sources)")
      ("Train.min_num_views", po::value<int>(&o.min_num_views)->default_value(o.min_num_views),
       "> 0: views per sample drawn in [min_num_views, num_views] (0 = always num_views)")
      ("Train.min_ring_views", po::value<int>(&o.min_ring_views)->default_value(o.min_ring_views),
       "> 0: cameras of an object-ring scene drawn in [min_ring_views, 49] (sparser rings, wider baselines)")
      ("Train.max_far_stretch", po::value<double>(&o.max_far_stretch)->default_value(o.max_far_stretch),
       "> 1.25: the far depth bound of a sample is stretched by a factor drawn in [1.25, max] (loose sparse ranges)")
      ("Train.min_near_stretch", po::value<double>(&o.min_near_stretch)->default_value(o.min_near_stretch),
       "< 0.75: the near depth bound is stretched by a factor drawn in [min, 0.75]")
      ("Train.ground_truth_seen_only",
       po::value<bool>(&o.ground_truth_seen_only)->default_value(o.ground_truth_seen_only),
       "1: the loss counts only the pixels some source sees (not occluded in it, within 1 %); validation counts all")
      ("Train.drop_worst_sources", po::value<int>(&o.drop_worst_sources)->default_value(o.drop_worst_sources),
       "per sample, this many worst-matching sources are left out of the variance (occluded sources)")
      ("Train.num_depth_planes", po::value<int>(&o.num_depth_planes)->default_value(o.num_depth_planes),
       "coarse depth planes D (multiple of 8)")
      ("Train.flow_scales", po::value<std::string>(&o.flow_scales)->default_value(o.flow_scales),
       "scales of the PointFlow iterations trained end to end (1 to 3)")
      ("Train.flow_step_fractions", po::value<std::string>(&o.flow_step_fractions)->default_value(o.flow_step_fractions),
       "their depth steps, as fractions of the coarse interval")
      ("Train.batch_size", po::value<int>(&o.batch_size)->default_value(o.batch_size), "samples per step")
      ("Train.steps_per_epoch", po::value<int>(&o.steps_per_epoch)->default_value(o.steps_per_epoch), "steps per epoch")
      ("Train.epochs", po::value<int>(&o.epochs)->default_value(o.epochs), "epochs in all (a resumed run continues to this)")
      ("Train.coarse_only_epochs", po::value<int>(&o.coarse_only_epochs)->default_value(o.coarse_only_epochs),
       "first epochs that train the coarse stage alone")
      ("Train.learning_rate", po::value<double>(&o.learning_rate)->default_value(o.learning_rate, Text(o.learning_rate)),
       "RMSprop learning rate")
      ("Train.learning_rate_decay",
       po::value<double>(&o.learning_rate_decay)->default_value(o.learning_rate_decay, Text(o.learning_rate_decay)),
       "learning-rate factor every decay_every_epochs")
      ("Train.decay_every_epochs", po::value<int>(&o.decay_every_epochs)->default_value(o.decay_every_epochs),
       "epochs between learning-rate decays")
      ("Train.weight_decay", po::value<double>(&o.weight_decay)->default_value(o.weight_decay, Text(o.weight_decay)),
       "L2 weight decay (not on normalisation parameters)")
      ("Train.batch_norm_momentum",
       po::value<double>(&o.batch_norm_momentum)->default_value(o.batch_norm_momentum, Text(o.batch_norm_momentum)),
       "weight of a step's statistics in the batch-norm running statistics inference uses (0.01 when fine-tuning "
       "on mixed real and rendered samples)")
      ("Train.normalization", po::value<std::string>(&o.normalization)->default_value(o.normalization),
       "batch_norm | group_norm (architecture; must match a checkpoint)")
      ("Train.seed", po::value<uint64_t>(&o.seed)->default_value(o.seed), "initialisation and training-scene seed")
      ("Train.samples_per_scene", po::value<int>(&o.samples_per_scene)->default_value(o.samples_per_scene),
       "reference views drawn from one rendered scene")
      ("Train.texture_dirs", po::value<std::string>(&o.texture_dirs)->default_value(o.texture_dirs, "\"\""),
       "comma-separated photo folders (empty = the Debian packages' folders)")
      ("Train.progress_every", po::value<int>(&o.progress_every)->default_value(o.progress_every),
       "steps between progress lines and log rows")
      ("Train.checkpoint_every_steps", po::value<int>(&o.checkpoint_every_steps)->default_value(o.checkpoint_every_steps),
       "steps between checkpoints")
      ("Train.checkpoint_every_minutes",
       po::value<double>(&o.checkpoint_every_minutes)->default_value(o.checkpoint_every_minutes, Text(o.checkpoint_every_minutes)),
       "minutes between checkpoints (whichever comes first)")
      ("Train.validation_samples", po::value<int>(&o.validation_samples)->default_value(o.validation_samples),
       "held-out validation samples scored at the end of every epoch (0 = none)")
      ("Train.validation_seed", po::value<uint64_t>(&o.validation_seed)->default_value(o.validation_seed),
       "base seed of the validation scenes")
      ("Train.resume", po::value<bool>(&o.resume)->default_value(o.resume),
       "continue from <output_path>/checkpoint.pmvs when it exists")
      ("Train.init_weights", po::value<std::string>(&o.init_weights)->default_value(o.init_weights, "\"\""),
       "weights to start a fresh run from (ignored when resuming)")
      ("Train.max_steps", po::value<int>(&o.max_steps)->default_value(o.max_steps),
       "stop this run after this many steps (-1 = run to the last epoch)")
      ("Train.num_threads", po::value<int>(&o.num_threads)->default_value(o.num_threads), "LibTorch threads (0 = all cores)")
      ("Train.device", po::value<std::string>(&o.device)->default_value(o.device),
       "auto (CUDA when LibTorch has a device, else the CPU), cpu or cuda")
      ("Train.curve_path", po::value<std::string>(&o.curve_path)->default_value(o.curve_path, "\"\""),
       "training curve PNG (empty = <output_path>/training_curve.png)")
      ("Train.real_data_path", po::value<std::string>(&o.real_data_path)->default_value(o.real_data_path, "\"\""),
       "comma-separated folders of real photographs with ground truth (e.g. ../shared/data/real-training-pairs; "
       "samples sharing a frame merge into multi-view scenes); empty = synthetic scenes only")
      ("Train.real_fraction", po::value<double>(&o.real_fraction)->default_value(o.real_fraction, Text(o.real_fraction)),
       "share of the steps that train on a real sample (with --Train.real_data_path)")
      ("Train.real_max_image_size", po::value<int>(&o.real_max_image_size)->default_value(o.real_max_image_size),
       "longest side real samples are scaled down to")
      ("Train.real_max_sources", po::value<int>(&o.real_max_sources)->default_value(o.real_max_sources),
       "sources of a real sample (the frames of its scene that see most of the reference)")
      ("Train.augment", po::value<bool>(&o.augment)->default_value(o.augment),
       "per-view photometric augmentation of every training view (exposure, white balance, tone, vignetting, "
       "blur, noise, JPEG: photometric_augmentation.h)")
      ("Train.real_validation_path",
       po::value<std::string>(&o.real_validation_path)->default_value(o.real_validation_path, "\"\""),
       "real multi-view validation after every epoch: a folder of two-view samples whose shared frames make scenes "
       "of 3+ views (e.g. ../shared/data/tum-rgbd-pairs); rows in <output_path>/real_validation.csv")
      ("Train.real_validation_views", po::value<int>(&o.real_validation_views)->default_value(o.real_validation_views),
       "reference views of the real validation (spread over its scenes)")
      ("Train.real_validation_max_image_size",
       po::value<int>(&o.real_validation_max_image_size)->default_value(o.real_validation_max_image_size),
       "longest side of the real validation images")
      ("Train.real_validation_register_poses",
       po::value<bool>(&o.real_validation_register_poses)->default_value(o.real_validation_register_poses),
       "register each real validation source pose to the images through the reference's ground truth first (sensor "
       "poses are off by a few pixels); the rows go to real_validation.csv either way");
  if (!ParseCommandOptions("train", kSummary, options, argc, argv)) return 0;
  o.Check();

  std::filesystem::create_directories(o.output_path);
  Paths paths;
  paths.checkpoint = o.output_path + "/checkpoint.pmvs";
  paths.weights = o.output_path + "/point_mvsnet.weights";
  paths.log = o.output_path + "/training_log.csv";
  paths.info = o.output_path + "/point_mvsnet.weights.txt";
  paths.curve = o.curve_path.empty() ? o.output_path + "/training_curve.png" : o.curve_path;

  TrainerOptions trainer_options;
  trainer_options.network = Network(o);
  trainer_options.learning_rate = o.learning_rate;
  trainer_options.learning_rate_decay = o.learning_rate_decay;
  trainer_options.decay_every_epochs = o.decay_every_epochs;
  trainer_options.weight_decay = o.weight_decay;
  trainer_options.batch_norm_momentum = o.batch_norm_momentum;
  trainer_options.coarse_only_epochs = o.coarse_only_epochs;
  trainer_options.seed = o.seed;
  trainer_options.num_threads = o.num_threads;
  trainer_options.device = o.device;
  Trainer trainer(trainer_options);
  const bool on_cuda = trainer.device() == "cuda";
  std::printf("Training on the %s\n", on_cuda ? "CUDA device" : "CPU");

  double hours_before = 0;
  if (o.resume && std::filesystem::exists(paths.checkpoint)) {
    trainer.LoadCheckpoint(paths.checkpoint);
    hours_before = TrimLog(paths.log, trainer.step());
    std::printf("Resuming from %s at step %lld (epoch %d, %.2f h trained)\n", paths.checkpoint.c_str(),
                static_cast<long long>(trainer.step()), trainer.epoch(), hours_before);
  } else {
    if (std::filesystem::exists(paths.log)) std::filesystem::remove(paths.log);  // a fresh run, a fresh log
    if (!o.init_weights.empty()) {
      trainer.LoadWeights(o.init_weights);
      std::printf("Starting from the weights %s\n", o.init_weights.c_str());
    }
  }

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
  const auto library = std::make_shared<const TextureLibrary>(TextureDirsFromList(o.texture_dirs));
  TrainingSampleGenerator train_data(data, DataSplit::kTrain, o.seed, library);

  // Real samples: every frame of every real scene that a source sees, drawn at random (with replacement) on the
  // steps that train on real data.
  std::vector<RealScene> real_scenes;
  std::vector<RealViewRef> real_views;
  RealSampleOptions real_options;
  real_options.max_image_size = o.real_max_image_size;
  real_options.max_sources = o.real_max_sources;
  real_options.ground_truth_seen_only = o.ground_truth_seen_only;
  if (!o.real_data_path.empty() && o.real_fraction > 0) {
    std::stringstream folders(o.real_data_path);
    std::string folder;
    while (std::getline(folders, folder, ',')) {
      if (folder.empty()) continue;
      std::vector<RealScene> scenes = ReadRealScenes(folder);
      real_scenes.insert(real_scenes.end(), std::make_move_iterator(scenes.begin()),
                         std::make_move_iterator(scenes.end()));
    }
    real_views = ListRealViews(real_scenes, real_options);
    if (real_views.empty()) throw std::runtime_error(o.real_data_path + ": no real view with a source");
    size_t frames = 0;
    for (const RealScene& scene : real_scenes) frames += scene.frames.size();
    std::printf("Real training data: %zu scenes, %zu frames, %zu reference views (%s)\n", real_scenes.size(), frames,
                real_views.size(), o.real_data_path.c_str());
  }
  PhotometricAugmentationOptions augmentation;
  augmentation.Check();
  auto augment = [&](TrainingSample* sample, int64_t step) {
    if (!o.augment) return;
    Random random(MixSeed(o.seed, 0xA06 + 7919 * static_cast<uint64_t>(step)));
    sample->reference.image = AugmentPhotometrically(sample->reference.image, augmentation, &random);
    for (InputView& source : sample->sources) source.image = AugmentPhotometrically(source.image, augmentation, &random);
  };
  // The sample of one step: real or synthetic by a draw of the step, so that a resumed run draws the same.
  auto training_sample = [&](int64_t step, int b) {
    const int64_t index = step * o.batch_size + b;
    Random draw(MixSeed(o.seed, 0x5EA1 + 104729 * static_cast<uint64_t>(index)));
    if (!real_views.empty() && draw.Bernoulli(o.real_fraction)) {
      const RealViewRef view = real_views[draw.UniformInt(0, static_cast<int>(real_views.size()) - 1)];
      RealSampleOptions options = real_options;
      options.range = data.DrawDepthRange(&draw);
      TrainingSample sample = LoadRealSample(real_scenes[view.scene], view.reference, options);
      augment(&sample, index);
      return sample;
    }
    TrainingSample sample = train_data.Sample(index);
    augment(&sample, index);
    return sample;
  };

  // Real multi-view validation: views spread evenly over the list, unaugmented, COLMAP's fixed range stretch.
  std::vector<TrainingSample> real_validation;
  if (!o.real_validation_path.empty() && o.real_validation_views > 0) {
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
                o.real_validation_path.c_str(), o.real_validation_register_poses ? "registered to the images" : "as given");
  }

  std::vector<TrainingSample> validation;
  if (o.validation_samples > 0) {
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
    TrainingSampleGenerator validation_data(validation_options, DataSplit::kValidation, o.validation_seed, library);
    for (int i = 0; i < o.validation_samples; ++i) validation.push_back(validation_data.Sample(i));
    std::printf("Rendered %d validation samples (held-out scenes and photos)\n", o.validation_samples);
  }

  std::signal(SIGINT, RequestStop);
  std::signal(SIGTERM, RequestStop);
  const int64_t last_step = static_cast<int64_t>(o.epochs) * o.steps_per_epoch;
  const auto session_start = std::chrono::steady_clock::now();
  auto hours_now = [&] {
    return hours_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count() / 3600;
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
         << "\ndrop_worst_sources=" << o.drop_worst_sources
         << "\nnormalization=" << o.normalization << "\nbatch_norm_momentum=" << o.batch_norm_momentum << "\ncoarse_only_epochs=" << o.coarse_only_epochs
         << "\ntrained_flow_scales=" << o.flow_scales << "\ntrained_flow_step_fractions=" << o.flow_step_fractions << "\n"
         << DataDescription(o, train_data.options());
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
    FillAccuracy(MeasureAccuracy(paths.weights, trainer_options.network, coarse_only, o.num_threads, on_cuda, validation),
                 &row);
    row.hours = hours_now();
    AppendTrainingLog(paths.log, row);
    if (!real_validation.empty()) ValidateOnRealViews(paths, trainer, o, row.hours, on_cuda, real_validation);
    std::printf("Validation after epoch %d (step %lld, %zu samples): loss %.4f (%s), "
                "range error %.4f, within 0.5%% / 1%% / 2%%: %.3f / %.3f / %.3f [%s] in %.1fs\n",
                trainer.epoch(), static_cast<long long>(row.step), validation.size(), row.loss, StageText(row).c_str(),
                row.range_error, row.within_0_5, row.within_1, row.within_2,
                coarse_only ? "coarse" : "final stage",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    std::fflush(stdout);
  };

  std::printf("Training to step %lld (%d epochs x %d steps, batch %d, %dx%d, %d views, D=%d, lr %g), step %lld now\n",
              static_cast<long long>(last_step), o.epochs, o.steps_per_epoch, o.batch_size, o.image_width,
              o.image_height, o.num_views, o.num_depth_planes, trainer.learning_rate(),
              static_cast<long long>(trainer.step()));
  std::fflush(stdout);
  // The starting weights' real validation, so that the curve of real_validation.csv has its origin.
  if (!real_validation.empty() && !std::filesystem::exists(o.output_path + "/real_validation.csv")) {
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
    for (int b = 0; b < o.batch_size; ++b) batch.push_back(training_sample(trainer.step(), b));
    const auto step_start = std::chrono::steady_clock::now();
    const TrainingLosses losses = trainer.Step(batch);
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
      trainer.SaveWeights(paths.weights + ".progress");
      FillAccuracy(MeasureAccuracy(paths.weights + ".progress", trainer_options.network, epoch < o.coarse_only_epochs,
                                   o.num_threads, on_cuda, {batch.front()}),
                   &row);
      std::filesystem::remove(paths.weights + ".progress");
      row.hours = hours_now();
      AppendTrainingLog(paths.log, row);
      std::printf("Step %lld / %lld (epoch %d, lr %.3g): loss %.4f (%s), "
                  "within 0.5%% / 1%% / 2%%: %.3f / %.3f / %.3f, %.2fs a step + %.2fs data\n",
                  static_cast<long long>(step), static_cast<long long>(last_step), trainer.epoch(), row.learning_rate,
                  row.loss, StageText(row).c_str(), row.within_0_5, row.within_1,
                  row.within_2, running.seconds / running.count, running.data_seconds / running.count);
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
  if (trainer.step() != checkpoint_step) save(stop_requested ? "stopped" : "end of run");
  std::printf("Trained to step %lld; %.2f h in all\n", static_cast<long long>(trainer.step()), hours_now());
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("train", RunTrain, kSummary);

}  // namespace mvs
