// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/training_run_options.h"

#include "colmap_plugin/formats/option_values.h"

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>

namespace mvs {

void TrainingRunOptions::Check() const {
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
  if (progress_every < 1 || checkpoint_every_steps < 1)
    fail("--Train.progress_every and checkpoint_every_steps must be >= 1");
  if (!(checkpoint_every_minutes > 0)) fail("--Train.checkpoint_every_minutes must be > 0");
  if (validation_samples < 0) fail("--Train.validation_samples must be >= 0");
  if (normalization != "batch_norm" && normalization != "group_norm")
    fail("--Train.normalization must be batch_norm or group_norm");
  if (coarse_cost != "variance" && coarse_cost != "group_correlation")
    fail("--Train.coarse_cost must be variance or group_correlation, got '" + coarse_cost + "'");
  if (correlation_groups < 1 || 64 % correlation_groups != 0) fail("--Train.correlation_groups must divide 64");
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
  if (!(workspace_fraction >= 0 && workspace_fraction <= 1)) fail("--Train.workspace_fraction must be in [0, 1]");
  if (!workspace_data_path.empty() && workspace_fraction > 0 && batch_size > 1)
    fail("--Train.workspace_data_path: workspace samples need --Train.batch_size 1 (their view counts differ)");
  if (workspace_max_image_size < 64) fail("--Train.workspace_max_image_size must be >= 64");
  if (workspace_max_sources < 1) fail("--Train.workspace_max_sources must be >= 1");
  if (workspace_labels != "geometric" && workspace_labels != "none")
    fail("--Train.workspace_labels must be geometric or none, got '" + workspace_labels + "'");
  if (!(photometric_smoothness >= 0)) fail("--Train.photometric_smoothness must be >= 0");
  if (real_validation_views < 0) fail("--Train.real_validation_views must be >= 0");
  const size_t flows = FlowScales().size();
  if (flows < 1 || flows > 3) fail("--Train.flow_scales needs 1 to 3 PointFlow iterations");
  if (FlowStepFractions().size() != flows)
    fail("--Train.flow_step_fractions needs one step per entry of --Train.flow_scales");
}

std::vector<double> TrainingRunOptions::FlowScales() const {
  return ParseNumberList(flow_scales, "train", "--Train.flow_scales");
}

std::vector<double> TrainingRunOptions::FlowStepFractions() const {
  return ParseNumberList(flow_step_fractions, "train", "--Train.flow_step_fractions");
}

NetworkConfig TrainingRunOptions::Network() const {
  NetworkConfig network = TrainingNetworkConfig();
  network.num_depth_planes = num_depth_planes;
  network.drop_worst_sources = drop_worst_sources;
  network.flow_scales = FlowScales();
  network.flow_step_fractions = FlowStepFractions();
  network.Check();
  network.normalization = normalization == "group_norm" ? Normalization::kGroupNorm : Normalization::kBatchNorm;
  network.coarse_cost = CoarseCostFromName(coarse_cost);
  network.correlation_groups = correlation_groups;
  return network;
}

std::string TrainingDataDescription(const TrainingRunOptions& options, const TrainingDataOptions& data) {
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
  if (!options.workspace_data_path.empty() && options.workspace_fraction > 0)
    out << "workspace_data=" << options.workspace_data_path
        << (options.workspace_labels == "none"
                ? " (photometric self-supervision: no labels, the sources warped into the reference, smoothness " +
                      std::to_string(options.photometric_smoothness) + ")"
                : " (self-training: the geometric depth maps of these dense workspaces as labels, no ground truth)")
        << ", " << 100 * options.workspace_fraction << " % of the steps, " << options.workspace_max_image_size
        << " px, up to " << options.workspace_max_sources << " sources\n";
  if (options.freeze_batch_norm) out << "freeze_batch_norm=1 (batch norm in inference mode, statistics unchanged)\n";
  if (options.statistics_only)
    out << "statistics_only=1 (these steps moved only the batch-norm running statistics; no parameter changed)\n";
  out << "augment="
      << (options.augment ? "per-view exposure, white balance, tone, vignetting, blur, noise, JPEG" : "none") << "\n";
  return out.str();
}

}  // namespace mvs
