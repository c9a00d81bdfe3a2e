// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet train: trains Point-MVSNet on synthetic scenes rendered in memory and real photographs with
// ground truth, with progress, a CSV log, atomic checkpoints that a later run resumes, a synthetic and a real
// validation pass per epoch and the training curve as a PNG. The run itself is
// pointmvsnet/training/training_run.h; this file parses the options and prints the outcome.
#include "colmap_plugin/commands/command.h"
#include "pointmvsnet/training/training_run.h"

#include <cstdio>
#include <string>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "train Point-MVSNet on synthetic scenes and real photographs with ground truth (checkpoints, resume, synthetic "
    "and real validation per epoch, CSV log, curve PNG)";

std::string Text(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

int RunTrain(int argc, char** argv) {
  namespace po = boost::program_options;
  TrainingRunOptions o;
  po::options_description options("Options");
  // clang-format off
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
      ("Train.coarse_cost", po::value<std::string>(&o.coarse_cost)->default_value(o.coarse_cost),
       "variance | group_correlation: the coarse cost volume (architecture; must match a checkpoint)")
      ("Train.correlation_groups", po::value<int>(&o.correlation_groups)->default_value(o.correlation_groups),
       "channel groups of the group_correlation cost (divides 64)")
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
      ("Train.init_weights_matching_only",
       po::value<bool>(&o.init_weights_matching_only)->default_value(o.init_weights_matching_only),
       "1: --Train.init_weights may be of another architecture; the tensors that fit by name and shape are taken, "
       "the rest keep their initialisation and are listed")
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
      ("Train.workspace_data_path",
       po::value<std::string>(&o.workspace_data_path)->default_value(o.workspace_data_path, "\"\""),
       "self-training on real photographs without ground truth: comma-separated COLMAP dense workspaces that "
       "patch_match_stereo has run on; their geometric depth maps (the depths the sources confirmed) are the labels, "
       "and the loss counts only those pixels")
      ("Train.workspace_fraction",
       po::value<double>(&o.workspace_fraction)->default_value(o.workspace_fraction, Text(o.workspace_fraction)),
       "share of the steps that train on a workspace sample (with --Train.workspace_data_path)")
      ("Train.workspace_max_image_size",
       po::value<int>(&o.workspace_max_image_size)->default_value(o.workspace_max_image_size),
       "longest side workspace samples are scaled down to")
      ("Train.workspace_max_sources", po::value<int>(&o.workspace_max_sources)->default_value(o.workspace_max_sources),
       "sources of a workspace sample, as patch_match_stereo picks them")
      ("Train.workspace_labels", po::value<std::string>(&o.workspace_labels)->default_value(o.workspace_labels),
       "geometric: the workspaces' geometric maps are the labels; none: no labels, the photometric "
       "self-supervision (SSIM + L1 of the best source warped through the predicted depth, edge-aware smoothness)")
      ("Train.photometric_smoothness", DoubleValue(&o.photometric_smoothness),
       "weight of the photometric loss's edge-aware smoothness term (--Train.workspace_labels none)")
      ("Train.freeze_batch_norm", po::value<bool>(&o.freeze_batch_norm)->default_value(o.freeze_batch_norm),
       "gradient steps run batch norm in inference mode: normalised by the running statistics, which stay as they "
       "are (at batch 1 a training-mode step normalises by one image)")
      ("Train.augment", po::value<bool>(&o.augment)->default_value(o.augment),
       "per-view photometric augmentation of every training view (exposure, white balance, tone, vignetting, "
       "blur, noise, JPEG: photometric_augmentation.h)")
      ("Train.statistics_only", po::value<bool>(&o.statistics_only)->default_value(o.statistics_only),
       "1: each step is a forward pass in training mode without gradients, so only the batch-norm running "
       "statistics move and no parameter changes; from --Train.init_weights they become the mean over the run's "
       "steps (--Train.batch_norm_momentum is not used). With --Train.real_fraction 1 it adapts the statistics "
       "inference uses to real photographs (docs/training.md)")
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
  // clang-format on
  if (!ParseCommandOptions("train", kSummary, options, argc, argv)) return 0;
  const TrainingRunResult result = RunTraining(o);
  std::printf("Trained to step %lld; %.2f h in all\n", static_cast<long long>(result.step), result.hours);
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("train", RunTrain, kSummary);

}  // namespace mvs
