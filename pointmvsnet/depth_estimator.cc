// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/depth_estimator.h"

#include "pointmvsnet/point_mvsnet.h"
#include "pointmvsnet/view_input.h"
#include "pointmvsnet/weights_file.h"

#include <chrono>
#include <stdexcept>
#include <thread>

namespace mvs {

bool CpuHasNativeBFloat16() {
#if defined(__GNUC__) && defined(__x86_64__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512bf16");
#else
  return false;
#endif
}

bool DepthEstimatorOptions::UsesBFloat16() const {
  return fused_kernels && (bfloat16 == 1 || (bfloat16 < 0 && CpuHasNativeBFloat16()));
}

void DepthEstimatorOptions::Check() const {
  network.Check();
  if (bfloat16 < -1 || bfloat16 > 1)
    throw std::invalid_argument("DepthEstimatorOptions: bfloat16 must be -1 (auto), 0 or 1");
  if (chunk_points < 1000) throw std::invalid_argument("DepthEstimatorOptions: chunk_points must be >= 1000");
  if (drop_worst_sources < -1)
    throw std::invalid_argument("DepthEstimatorOptions: drop_worst_sources must be >= 0 (or -1: as trained)");
  if (num_threads < 0) throw std::invalid_argument("DepthEstimatorOptions: num_threads must be >= 0");
  if (max_image_size > 0 && max_image_size < 64)
    throw std::invalid_argument("DepthEstimatorOptions: max_image_size must be >= 64 (or <= 0 for none)");
  if (coarse_max_image_size > 0 && coarse_max_image_size < 64)
    throw std::invalid_argument("DepthEstimatorOptions: coarse_max_image_size must be >= 64 (or <= 0 for none)");
  working.Check("DepthEstimatorOptions: ");
  if (foveation_dilation < 0) throw std::invalid_argument("DepthEstimatorOptions: foveation_dilation must be >= 0");
  if (foveation_tile_size < 1) throw std::invalid_argument("DepthEstimatorOptions: foveation_tile_size must be >= 1");
  if (cuda_device_index < 0) throw std::invalid_argument("DepthEstimatorOptions: cuda_device_index must be >= 0");
}

int DepthEstimator::NumCudaDevices() {
  return torch::cuda::is_available() ? static_cast<int>(torch::cuda::device_count()) : 0;
}

struct DepthEstimator::Impl {
  DepthEstimatorOptions options;
  PointMVSNet model{nullptr};
  torch::Device device{torch::kCPU};
};

namespace {

std::unique_ptr<DepthEstimator::Impl> MakeImpl(const DepthEstimatorOptions& options) {
  options.Check();
  auto impl = std::make_unique<DepthEstimator::Impl>();
  impl->options = options;
  const int threads = options.num_threads > 0 ? options.num_threads
                                              : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(threads);
  KeepFreedMemory();
  if (options.use_cuda && torch::cuda::is_available()) {
    const int count = static_cast<int>(torch::cuda::device_count());
    if (options.cuda_device_index >= count) {
      throw std::invalid_argument("CUDA device " + std::to_string(options.cuda_device_index) + " does not exist (" +
                                  std::to_string(count) + " devices)");
    }
    impl->device = torch::Device(torch::kCUDA, static_cast<c10::DeviceIndex>(options.cuda_device_index));
  }
  return impl;
}

std::vector<float> CropToVector(const torch::Tensor& map, int width, int height) {
  const torch::Tensor cropped = map.index({0, 0, torch::indexing::Slice(0, height), torch::indexing::Slice(0, width)})
                                    .to(torch::kCPU, torch::kFloat32)
                                    .contiguous();
  return std::vector<float>(cropped.data_ptr<float>(), cropped.data_ptr<float>() + cropped.numel());
}

}  // namespace

// One line for the user: LibTorch's message without its C++ backtrace, and allocation failures said as such.
static std::string LibTorchErrorLine(const c10::Error& error) {
  std::string message = error.what_without_backtrace();
  message = message.substr(0, message.find('\n'));
  const bool out_of_memory =
      message.find("allocate") != std::string::npos || message.find("out of memory") != std::string::npos;
  if (out_of_memory) {
    return "out of memory in the network (" + message +
           "); lower --PatchMatchStereo.max_image_size or "
           "--PointMVSNet.num_depth_planes";
  }
  return "the network failed: " + message;
}

DepthEstimator::DepthEstimator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DepthEstimator::~DepthEstimator() = default;

std::unique_ptr<DepthEstimator> DepthEstimator::Create(const DepthEstimatorOptions& options,
                                                       const std::string& weights_path) {
  auto impl = MakeImpl(options);
  const WeightsFile file = ReadWeightsFile(weights_path);
  NetworkConfig config = options.network;
  config.UseArchitectureOf(file.config);
  config.drop_worst_sources =
      options.drop_worst_sources >= 0 ? options.drop_worst_sources : file.config.drop_worst_sources;
  impl->options.network = config;
  impl->model = PointMVSNet(config);
  LoadModuleTensors(file, *impl->model, weights_path);
  impl->model->to(impl->device);
  impl->model->eval();
  return std::unique_ptr<DepthEstimator>(new DepthEstimator(std::move(impl)));
}

std::unique_ptr<DepthEstimator> DepthEstimator::CreateRandom(const DepthEstimatorOptions& options, uint64_t seed) {
  auto impl = MakeImpl(options);
  if (options.drop_worst_sources >= 0) impl->options.network.drop_worst_sources = options.drop_worst_sources;
  impl->model = PointMVSNet(impl->options.network);
  impl->model->Initialize(seed);
  impl->model->to(impl->device);
  impl->model->eval();
  return std::unique_ptr<DepthEstimator>(new DepthEstimator(std::move(impl)));
}

const DepthEstimatorOptions& DepthEstimator::options() const { return impl_->options; }

void DepthEstimator::SaveWeights(const std::string& path) const {
  WeightsFile file;
  file.config = impl_->options.network;
  file.tensors = ModuleTensors(*impl_->model);
  WriteWeightsFile(path, file);
}

int64_t DepthEstimator::NumParameters() const {
  int64_t count = 0;
  for (const auto& p : impl_->model->parameters()) count += p.numel();
  return count;
}

std::string DepthEstimator::DeviceName() const {
  const bool cpu = impl_->device.is_cpu();
  return impl_->device.str() + (cpu && impl_->options.UsesBFloat16() ? " (PointFlow's products in bfloat16)" : "");
}

DepthEstimate DepthEstimator::Estimate(const InputView& reference, const std::vector<InputView>& sources,
                                       double depth_min, double depth_max, const cv::Mat* roi_mask) const {
  try {
    return EstimateUnguarded(reference, sources, depth_min, depth_max, roi_mask);
  } catch (const c10::Error& error) {
    throw std::runtime_error(LibTorchErrorLine(error));
  }
}

DepthEstimate DepthEstimator::EstimateUnguarded(const InputView& reference, const std::vector<InputView>& sources,
                                                double depth_min, double depth_max, const cv::Mat* roi_mask) const {
  const auto start = std::chrono::steady_clock::now();
  if (sources.empty()) throw std::invalid_argument("DepthEstimator::Estimate: need at least one source view");
  if (!(depth_min > 0) || !(depth_max > depth_min))
    throw std::invalid_argument("DepthEstimator::Estimate: need 0 < depth_min < depth_max, got " +
                                std::to_string(depth_min) + ", " + std::to_string(depth_max));
  const DepthEstimatorOptions& options = impl_->options;
  c10::InferenceMode inference_mode;
  const int max_image_size =
      options.working.StageMaxImageSize(reference.image.cols, reference.image.rows, options.max_image_size);
  const int coarse_downscale = CoarseDownscale(
      NetworkImageSize(reference.image.cols, reference.image.rows, max_image_size), options.coarse_max_image_size);
  std::vector<PreparedView> views;
  views.push_back(PrepareView(reference, max_image_size, impl_->device));
  for (const InputView& source : sources) views.push_back(PrepareView(source, max_image_size, impl_->device));
  const ModelInput input = BatchInput({views}, {depth_min}, {depth_max});

  RunSettings settings;
  settings.chunk_points = options.chunk_points;
  settings.fused_kernels = options.fused_kernels;
  settings.bfloat16 = options.UsesBFloat16();
  settings.coarse_downscale = coarse_downscale;
  settings.stage_observer = options.stage_observer;
  if (roi_mask != nullptr) {
    settings.foveation.mode = Foveation::Mode::kMask;
    settings.foveation.mask = PrepareMap(*roi_mask, views[0], /*nearest=*/true) > 0.5;
  } else if (options.foveation == FoveationMode::kAuto) {
    settings.foveation.mode = Foveation::Mode::kAuto;
  }
  settings.foveation.confidence_threshold = options.foveation_confidence_threshold;
  settings.foveation.gradient_threshold = options.foveation_gradient_threshold;
  settings.foveation.dilation = options.foveation_dilation;
  settings.foveation.tile_size = options.foveation_tile_size;
  const ModelOutput output = impl_->model->forward(input, settings);

  const StageOutput& last = output.final_stage();
  DepthEstimate estimate;
  estimate.width = static_cast<int>(std::lround(views[0].width * last.scale));
  estimate.height = static_cast<int>(std::lround(views[0].height * last.scale));
  const int64_t h = last.depth.size(2), w = last.depth.size(3);
  const torch::Tensor coarse_confidence = UpsampleNearest(output.coarse.confidence, h, w);
  estimate.depth = CropToVector(last.depth, estimate.width, estimate.height);
  estimate.coarse_confidence = CropToVector(coarse_confidence, estimate.width, estimate.height);
  estimate.flow_confidence = CropToVector(last.confidence, estimate.width, estimate.height);
  for (const StageOutput& stage : output.timings) {
    estimate.stages.push_back(
        {stage.name, stage.seconds, stage.macs, stage.points_processed, stage.points_refined, stage.points_full});
    estimate.points_processed += stage.points_processed;
    estimate.points_refined += stage.points_refined;
    estimate.points_full += stage.points_full;
  }
  estimate.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return estimate;
}

}  // namespace mvs
