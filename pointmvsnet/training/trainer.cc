// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/trainer.h"

#include "pointmvsnet/network/layers.h"
#include "pointmvsnet/point_mvsnet.h"
#include "pointmvsnet/training/photometric_loss.h"
#include "pointmvsnet/view_input.h"
#include "pointmvsnet/weights_file.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace mvs {

void TrainerOptions::Check() const {
  network.Check();
  if (!(learning_rate > 0)) throw std::invalid_argument("TrainerOptions: learning_rate must be > 0");
  if (!(rmsprop_alpha > 0 && rmsprop_alpha < 1))
    throw std::invalid_argument("TrainerOptions: rmsprop_alpha must be in (0, 1)");
  if (weight_decay < 0) throw std::invalid_argument("TrainerOptions: weight_decay must be >= 0");
  if (!(learning_rate_decay > 0 && learning_rate_decay <= 1))
    throw std::invalid_argument("TrainerOptions: learning_rate_decay must be in (0, 1]");
  if (decay_every_epochs < 1) throw std::invalid_argument("TrainerOptions: decay_every_epochs must be >= 1");
  if (coarse_only_epochs < 0) throw std::invalid_argument("TrainerOptions: coarse_only_epochs must be >= 0");
  if (!(batch_norm_momentum > 0 && batch_norm_momentum <= 1))
    throw std::invalid_argument("TrainerOptions: batch_norm_momentum must be in (0, 1]");
  if (device != "auto" && device != "cpu" && device != "cuda")
    throw std::invalid_argument("TrainerOptions: device must be auto, cpu or cuda, got '" + device + "'");
  if (statistics_chunk_points != 0 && statistics_chunk_points < 1000)
    throw std::invalid_argument("TrainerOptions: statistics_chunk_points must be 0 (one tile) or >= 1000");
  if (statistics_coarse_max_image_size != 0 && statistics_coarse_max_image_size < 64)
    throw std::invalid_argument("TrainerOptions: statistics_coarse_max_image_size must be 0 (none) or >= 64");
  if (unlabelled_loss != "none" && unlabelled_loss != "photometric")
    throw std::invalid_argument("TrainerOptions: unlabelled_loss must be none or photometric, got '" + unlabelled_loss +
                                "'");
  PhotometricLossOptions{photometric_ssim_weight, photometric_smoothness_weight}.Check();
}

struct Trainer::Impl {
  TrainerOptions options;
  PointMVSNet model{nullptr};
  std::unique_ptr<torch::optim::RMSprop> optimizer;
  std::vector<std::string> parameter_names;  // in optimiser order (decay group, then the others)
  std::vector<torch::Tensor> parameters;
  int epoch = 0;
  int64_t step = 0;
  torch::Device device{torch::kCPU};

  void BuildOptimizer() {
    std::vector<torch::Tensor> decay, no_decay;
    std::vector<std::string> decay_names, no_decay_names;
    for (const auto& item : model->named_parameters(true)) {
      if (IsNormParameter(item.key())) {
        no_decay.push_back(item.value());
        no_decay_names.push_back(item.key());
      } else {
        decay.push_back(item.value());
        decay_names.push_back(item.key());
      }
    }
    parameter_names = decay_names;
    parameter_names.insert(parameter_names.end(), no_decay_names.begin(), no_decay_names.end());
    parameters = decay;
    parameters.insert(parameters.end(), no_decay.begin(), no_decay.end());
    auto options_for = [this](double weight_decay) {
      auto o = std::make_unique<torch::optim::RMSpropOptions>(options.learning_rate);
      o->alpha(options.rmsprop_alpha).weight_decay(weight_decay);
      return o;
    };
    std::vector<torch::optim::OptimizerParamGroup> groups;
    groups.emplace_back(decay, options_for(options.weight_decay));
    groups.emplace_back(no_decay, options_for(0.0));
    optimizer = std::make_unique<torch::optim::RMSprop>(groups, torch::optim::RMSpropOptions(options.learning_rate));
  }

  // f(options, num_batches_tracked) for every batch-norm layer.
  template <typename F>
  void ForEachBatchNorm(F f) {
    for (const auto& module : model->modules(/*include_self=*/false)) {
      if (auto* bn = module->as<torch::nn::BatchNorm1dImpl>()) f(bn->options, bn->num_batches_tracked);
      if (auto* bn = module->as<torch::nn::BatchNorm2dImpl>()) f(bn->options, bn->num_batches_tracked);
      if (auto* bn = module->as<torch::nn::BatchNorm3dImpl>()) f(bn->options, bn->num_batches_tracked);
    }
  }
  void SetBatchNormMomentum(double momentum) {
    ForEachBatchNorm([momentum](torch::nn::BatchNormOptions& o, torch::Tensor&) { o.momentum(momentum); });
  }

  double LearningRate() const {
    return options.learning_rate * std::pow(options.learning_rate_decay, epoch / options.decay_every_epochs);
  }
  void ApplyLearningRate() {
    for (auto& group : optimizer->param_groups())
      static_cast<torch::optim::RMSpropOptions&>(group.options()).lr(LearningRate());
  }

  // Forward and the loss of every stage. `statistics_pass`: inference's tiles and coarse decimation
  // (options.statistics_*), and unlabelled samples are taken (no losses then).
  std::vector<torch::Tensor> Losses(const std::vector<TrainingSample>& batch, bool train, bool statistics_pass = false,
                                    int coarse_downscale = 0) {
    if (batch.empty()) throw std::invalid_argument("Trainer: empty batch");
    const bool labelled = !batch.front().depth.empty();
    std::vector<std::vector<PreparedView>> samples;
    std::vector<double> depth_min, depth_max;
    std::vector<torch::Tensor> truths;
    for (const TrainingSample& sample : batch) {
      if (sample.depth.empty() && !statistics_pass && options.unlabelled_loss == "none")
        throw std::invalid_argument("Trainer: a sample has no ground-truth depth (unlabelled_loss none)");
      if (sample.depth.empty() && !statistics_pass && sample.sources.empty())
        throw std::invalid_argument("Trainer: an unlabelled sample needs a source view for the photometric loss");
      if (sample.depth.empty() == labelled)
        throw std::invalid_argument("Trainer: a batch mixes labelled and unlabelled samples");
      std::vector<PreparedView> views{PrepareView(sample.reference, options.max_image_size, device)};
      for (const InputView& source : sample.sources)
        views.push_back(PrepareView(source, options.max_image_size, device));
      if (labelled) truths.push_back(PrepareMap(sample.depth, views[0], /*nearest=*/true));
      samples.push_back(std::move(views));
      depth_min.push_back(sample.depth_min);
      depth_max.push_back(sample.depth_max);
    }
    const ModelInput input = BatchInput(samples, depth_min, depth_max);
    RunSettings settings;
    settings.num_flow_iterations = epoch < options.coarse_only_epochs && train ? 0 : -1;
    settings.chunk_points = int64_t{1} << 40;  // one tile: the whole map takes part in the gradient
    if (statistics_pass && options.statistics_chunk_points > 0) settings.chunk_points = options.statistics_chunk_points;
    if (statistics_pass && coarse_downscale > 0) {
      settings.coarse_downscale = coarse_downscale;
    } else if (statistics_pass) {
      const cv::Mat& image = batch.front().reference.image;
      settings.coarse_downscale = CoarseDownscale(NetworkImageSize(image.cols, image.rows, options.max_image_size),
                                                  options.statistics_coarse_max_image_size);
    }
    // A pass that moves only the feature networks' statistics needs nothing after them.
    settings.features_only =
        statistics_pass && !options.statistics_modules.empty() &&
        std::all_of(options.statistics_modules.begin(), options.statistics_modules.end(),
                    [](const std::string& name) { return name == "coarse_feature" || name == "flow_feature"; });
    const ModelOutput output = model->forward(input, settings);
    if (settings.features_only || (!labelled && statistics_pass)) return {};
    if (!labelled) {  // self-supervised: the photometric loss of every stage's depth
      const PhotometricLossOptions photometric{options.photometric_ssim_weight, options.photometric_smoothness_weight};
      std::vector<torch::Tensor> losses{
          PhotometricLoss(output.coarse.depth, output.coarse.scale, input, photometric).total};
      for (const StageOutput& flow : output.flows)
        losses.push_back(PhotometricLoss(flow.depth, flow.scale, input, photometric).total);
      return losses;
    }
    const torch::Tensor truth = torch::cat(truths, 0);
    std::vector<const StageOutput*> stages{&output.coarse};
    for (const StageOutput& flow : output.flows) stages.push_back(&flow);
    std::vector<torch::Tensor> losses;
    for (const StageOutput* stage : stages) {
      const int64_t factor = static_cast<int64_t>(std::llround(1.0 / stage->scale));
      using torch::indexing::Slice;
      // Nearest ground truth at the stage's pixels: pixel (c, r) is input pixel (c * factor, r * factor).
      const torch::Tensor gt = truth.index(
          {Slice(), Slice(), Slice(0, torch::indexing::None, factor), Slice(0, torch::indexing::None, factor)});
      const torch::Tensor valid = gt > 0;
      if (!valid.any().item<bool>()) {
        losses.push_back(torch::zeros({}, truth.options()));
        continue;
      }
      const torch::Tensor error = ((stage->depth - gt).abs() / stage->step).masked_select(valid);
      losses.push_back(error.mean());
    }
    return losses;
  }
};

Trainer::Trainer(const TrainerOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Check();
  impl_->options = options;
  torch::set_num_threads(options.num_threads > 0 ? options.num_threads
                                                 : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  KeepFreedMemory();
  if (options.device == "cuda" && !torch::cuda::is_available())
    throw std::runtime_error("Trainer: device cuda requested, but this LibTorch has no CUDA device");
  if (options.device != "cpu" && torch::cuda::is_available()) impl_->device = torch::Device(torch::kCUDA);
  impl_->model = PointMVSNet(options.network);
  impl_->model->Initialize(options.seed);  // on the CPU, so that a seed gives the same weights everywhere
  impl_->SetBatchNormMomentum(options.batch_norm_momentum);
  impl_->model->to(impl_->device);
  impl_->BuildOptimizer();
}

Trainer::~Trainer() = default;

void Trainer::LoadWeights(const std::string& path) {
  const WeightsFile file = ReadWeightsFile(path);
  if (!file.config.SameArchitecture(impl_->options.network))
    throw std::runtime_error(path + ": the weights' architecture differs from the trainer's configuration");
  LoadModuleTensors(file, *impl_->model, path);
}

std::vector<std::string> Trainer::LoadMatchingWeights(const std::string& path) {
  const WeightsFile file = ReadWeightsFile(path);
  std::vector<std::string> left_out;
  LoadModuleTensors(file, *impl_->model, path, &left_out);
  return left_out;
}

void Trainer::SaveWeights(const std::string& path, const std::map<std::string, std::string>& metadata) const {
  WeightsFile file;
  file.config = impl_->options.network;
  file.tensors = ModuleTensors(*impl_->model);
  file.metadata = metadata;
  file.metadata["epoch"] = std::to_string(impl_->epoch);
  file.metadata["step"] = std::to_string(impl_->step);
  WriteWeightsFile(path, file);
}

void Trainer::SaveCheckpoint(const std::string& path) const {
  WeightsFile file;
  file.kind = "checkpoint";
  file.config = impl_->options.network;
  file.tensors = ModuleTensors(*impl_->model);
  file.metadata["epoch"] = std::to_string(impl_->epoch);
  file.metadata["step"] = std::to_string(impl_->step);
  auto& state = impl_->optimizer->state();
  for (size_t i = 0; i < impl_->parameters.size(); ++i) {
    const auto found = state.find(c10::guts::to_string(impl_->parameters[i].unsafeGetTensorImpl()));
    if (found == state.end()) continue;
    const auto& rms = static_cast<const torch::optim::RMSpropParamState&>(*found->second);
    const std::string prefix = "optimizer/" + impl_->parameter_names[i] + "/";
    file.tensors.emplace_back(prefix + "square_avg", rms.square_avg().to(torch::kCPU));
    file.tensors.emplace_back(prefix + "step", torch::tensor({rms.step()}, torch::kInt64));
  }
  WriteWeightsFile(path, file);
}

void Trainer::LoadCheckpoint(const std::string& path) {
  const WeightsFile file = ReadWeightsFile(path);
  if (file.kind != "checkpoint")
    throw std::runtime_error(path + ": not a training checkpoint (kind=" + file.kind + ")");
  if (!file.config.SameArchitecture(impl_->options.network))
    throw std::runtime_error(path + ": the checkpoint's architecture differs from the trainer's configuration");
  LoadModuleTensors(file, *impl_->model, path);
  auto& state = impl_->optimizer->state();
  state.clear();
  for (size_t i = 0; i < impl_->parameters.size(); ++i) {
    const std::string prefix = "optimizer/" + impl_->parameter_names[i] + "/";
    const torch::Tensor* square_avg = file.Find(prefix + "square_avg");
    const torch::Tensor* step = file.Find(prefix + "step");
    if (square_avg == nullptr || step == nullptr) continue;
    if (square_avg->sizes() != impl_->parameters[i].sizes())
      throw std::runtime_error(path + ": optimiser state of '" + impl_->parameter_names[i] + "' has the wrong shape");
    auto rms = std::make_unique<torch::optim::RMSpropParamState>();
    rms->step(step->item<int64_t>());
    rms->square_avg(square_avg->to(impl_->device, /*non_blocking=*/false, /*copy=*/true));
    state[c10::guts::to_string(impl_->parameters[i].unsafeGetTensorImpl())] = std::move(rms);
  }
  auto counter = [&](const char* key) {
    const auto found = file.metadata.find(key);
    if (found == file.metadata.end()) throw std::runtime_error(path + ": checkpoint lacks '" + key + "'");
    return std::stoll(found->second);
  };
  impl_->epoch = static_cast<int>(counter("epoch"));
  impl_->step = counter("step");
  impl_->ApplyLearningRate();
}

void Trainer::SetEpoch(int epoch) {
  if (epoch < 0) throw std::invalid_argument("Trainer::SetEpoch: epoch must be >= 0");
  impl_->epoch = epoch;
  impl_->ApplyLearningRate();
}

int Trainer::epoch() const { return impl_->epoch; }
int64_t Trainer::step() const { return impl_->step; }
std::string Trainer::device() const { return impl_->device.is_cuda() ? "cuda" : "cpu"; }
double Trainer::learning_rate() const { return impl_->LearningRate(); }

static TrainingLosses ToLosses(const std::vector<torch::Tensor>& terms) {
  TrainingLosses losses;
  for (const torch::Tensor& term : terms) losses.stages.push_back(term.item<double>());
  for (double value : losses.stages) losses.total += value / losses.stages.size();
  return losses;
}

TrainingLosses Trainer::Step(const std::vector<TrainingSample>& batch) {
  impl_->model->train();
  if (impl_->options.freeze_batch_norm) {
    for (const auto& module : impl_->model->modules(/*include_self=*/false)) {
      if (module->as<torch::nn::BatchNorm1dImpl>() || module->as<torch::nn::BatchNorm2dImpl>() ||
          module->as<torch::nn::BatchNorm3dImpl>())
        module->eval();
    }
  }
  const std::vector<torch::Tensor> terms = impl_->Losses(batch, /*train=*/true);
  const torch::Tensor total = torch::stack(terms).mean();
  impl_->optimizer->zero_grad();
  total.backward();
  impl_->optimizer->step();
  ++impl_->step;
  return ToLosses(terms);
}

TrainingLosses Trainer::UpdateStatistics(const std::vector<TrainingSample>& batch, int coarse_downscale) {
  torch::NoGradGuard no_grad;
  impl_->model->train();  // batch norm normalises by the batch and updates its running statistics
  // A layer runs once per view (the feature nets) or per iteration, so a step updates it several times. Without a
  // momentum LibTorch keeps the cumulative mean over its num_batches_tracked updates: counted from step 0, the
  // statistics are the mean over every update of the run, and a resumed checkpoint carries the count.
  if (impl_->step == 0)
    impl_->ForEachBatchNorm([](torch::nn::BatchNormOptions&, torch::Tensor& count) { count.zero_(); });
  impl_->ForEachBatchNorm([](torch::nn::BatchNormOptions& o, torch::Tensor&) { o.momentum(c10::nullopt); });
  // Layers left out keep their statistics: copies put back after the pass.
  std::vector<std::pair<torch::Tensor, torch::Tensor>> kept;  // (buffer, copy)
  if (!impl_->options.statistics_modules.empty()) {
    for (const auto& item : impl_->model->named_buffers(/*recurse=*/true)) {
      bool moves = false;
      for (const std::string& prefix : impl_->options.statistics_modules) moves |= item.key().rfind(prefix, 0) == 0;
      if (!moves) kept.emplace_back(item.value(), item.value().clone());
    }
  }
  // train=false: every PointFlow iteration runs, whatever the coarse-only phase, since inference runs them all.
  const TrainingLosses losses =
      ToLosses(impl_->Losses(batch, /*train=*/false, /*statistics_pass=*/true, coarse_downscale));
  for (auto& [buffer, copy] : kept) buffer.copy_(copy);
  impl_->SetBatchNormMomentum(impl_->options.batch_norm_momentum);
  ++impl_->step;
  return losses;
}

TrainingLosses Trainer::Evaluate(const std::vector<TrainingSample>& batch) const {
  torch::NoGradGuard no_grad;
  impl_->model->eval();
  const TrainingLosses losses = ToLosses(impl_->Losses(batch, /*train=*/false));
  impl_->model->train();
  return losses;
}

PhotometricCheck Trainer::CheckPhotometricLoss(const TrainingSample& sample) const {
  if (sample.depth.empty())
    throw std::invalid_argument("Trainer::CheckPhotometricLoss: the sample has no ground truth");
  if (sample.sources.empty()) throw std::invalid_argument("Trainer::CheckPhotometricLoss: the sample has no source");
  torch::NoGradGuard no_grad;
  impl_->model->eval();
  const TrainerOptions& o = impl_->options;
  std::vector<PreparedView> views{PrepareView(sample.reference, o.max_image_size, impl_->device)};
  for (const InputView& source : sample.sources) views.push_back(PrepareView(source, o.max_image_size, impl_->device));
  const torch::Tensor truth = PrepareMap(sample.depth, views[0], /*nearest=*/true);
  const ModelInput input = BatchInput({views}, {sample.depth_min}, {sample.depth_max});
  RunSettings settings;
  settings.chunk_points = int64_t{1} << 40;  // as the gradient steps run it
  const ModelOutput output = impl_->model->forward(input, settings);
  impl_->model->train();
  const StageOutput& last = output.flows.empty() ? output.coarse : output.flows.back();
  const int64_t factor = static_cast<int64_t>(std::llround(1.0 / last.scale));
  using torch::indexing::Slice;
  const torch::Tensor gt =
      truth.index({Slice(), Slice(), Slice(0, torch::indexing::None, factor), Slice(0, torch::indexing::None, factor)});
  const torch::Tensor valid = gt > 0;
  const PhotometricLossOptions photometric{o.photometric_ssim_weight, 0.0};
  PhotometricCheck check;
  check.at_prediction = PhotometricLoss(last.depth, last.scale, input, photometric).photometric.item<double>();
  check.at_truth =
      PhotometricLoss(torch::where(valid, gt, last.depth), last.scale, input, photometric).photometric.item<double>();
  check.truth_fraction = valid.to(torch::kFloat).mean().item<double>();
  return check;
}

}  // namespace mvs
