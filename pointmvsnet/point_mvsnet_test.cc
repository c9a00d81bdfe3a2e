// SPDX-License-Identifier: BSD-3-Clause
// The whole model through DepthEstimator: output geometry, scale, tiling and batch invariance, weights
// files, image sizes, foveated inference.
#include "pointmvsnet/point_mvsnet.h"
#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/research/plane_scene.h"
#include "pointmvsnet/view_input.h"
#include "pointmvsnet/weights_file.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <unistd.h>

namespace mvs {
namespace {

DepthEstimatorOptions SmallOptions() {
  DepthEstimatorOptions options;
  options.network.num_depth_planes = 16;
  return options;
}

research::PlaneScene SmallScene(int width = 128, int height = 96) {
  const research::PlaneScene scene =
      research::RenderPlaneScene(width, height, 4.0, {{0.08, 0.0}, {-0.08, 0.01}, {0.0, 0.08}});
  return research::MoveWorld(scene, Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
                             Eigen::Vector3d(0.5, -1.0, 2.0));
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("pointmvsnet_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

double MaxRelativeDifference(const std::vector<float>& a, const std::vector<float>& b, double scale_b = 1.0) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i)
    worst = std::max(worst, std::abs(a[i] * scale_b - b[i]) / std::max(1e-12, std::abs(static_cast<double>(b[i]))));
  return worst;
}

double MaxAbsoluteDifference(const std::vector<float>& a, const std::vector<float>& b) {
  double worst = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i)
    worst = std::max(worst, std::abs(static_cast<double>(a[i]) - b[i]));
  return worst;
}

TEST(DepthEstimator, OutputsMapsAtTheLastIterationsResolution) {
  const auto estimator = DepthEstimator::CreateRandom(SmallOptions(), 1);
  const research::PlaneScene scene = SmallScene();
  const DepthEstimate estimate = estimator->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  EXPECT_EQ(estimate.width, 64);
  EXPECT_EQ(estimate.height, 48);
  ASSERT_EQ(estimate.depth.size(), 64u * 48u);
  for (size_t i = 0; i < estimate.depth.size(); ++i) {
    ASSERT_TRUE(std::isfinite(estimate.depth[i]));
    // Coarse depth within the range, each flow iteration moves it by at most m steps.
    EXPECT_GT(estimate.depth[i], 2.0 - 2 * (1.0 + 0.75 + 0.15) * 4.0 / 15);
    EXPECT_LT(estimate.depth[i], 6.0 + 2 * (1.0 + 0.75 + 0.15) * 4.0 / 15);
    EXPECT_GE(estimate.coarse_confidence[i], 0.0f);
    EXPECT_LE(estimate.coarse_confidence[i], 1.0f + 1e-5f);
    EXPECT_GE(estimate.flow_confidence[i], 0.0f);
    EXPECT_LE(estimate.flow_confidence[i], 1.0f + 1e-5f);
  }
  std::vector<std::string> names;
  for (const StageReport& stage : estimate.stages) names.push_back(stage.name);
  EXPECT_EQ(names, (std::vector<std::string>{"features", "cost_volume", "volume_cnn", "flow_1", "flow_2", "flow_3"}));
  EXPECT_GT(estimate.stages[0].macs, 0);
  EXPECT_EQ(estimate.points_full, estimate.points_refined);
  EXPECT_NEAR(estimator->NumParameters(), 0.70e6, 0.1e6);  // spec: about 0.70 M parameters
}

TEST(DepthEstimator, ScaledSceneGivesScaledDepth) {
  const auto estimator = DepthEstimator::CreateRandom(SmallOptions(), 2);
  const research::PlaneScene scene = SmallScene();
  const research::PlaneScene scaled = research::ScaleScene(scene, 1000.0);
  const DepthEstimate a = estimator->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  const DepthEstimate b = estimator->Estimate(scaled.reference, scaled.sources, 2000.0, 6000.0);
  EXPECT_LT(MaxRelativeDifference(a.depth, b.depth, 1000.0), 1e-4);
  EXPECT_LT(MaxAbsoluteDifference(a.coarse_confidence, b.coarse_confidence), 1e-3);
  EXPECT_LT(MaxAbsoluteDifference(a.flow_confidence, b.flow_confidence), 1e-3);
}

TEST(DepthEstimator, TilingDoesNotChangeTheResult) {
  DepthEstimatorOptions whole = SmallOptions(), tiled = SmallOptions();
  whole.chunk_points = int64_t{1} << 30;
  tiled.chunk_points = 5 * 20 * 20;  // squares of 8 x 8 pixels plus halo at every iteration
  const research::PlaneScene scene = SmallScene();
  const DepthEstimate a = DepthEstimator::CreateRandom(whole, 3)->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  const DepthEstimate b = DepthEstimator::CreateRandom(tiled, 3)->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  EXPECT_GT(b.points_processed, a.points_processed);  // the halos were recomputed, so it really tiled
  // Convolutions over a different number of points may block their sums differently (oneDNN), and three
  // iterations of random weights amplify that float noise; a wrong halo or graph gives differences of a
  // whole step (~1e-2 relative here).
  EXPECT_LT(MaxRelativeDifference(a.depth, b.depth), 1e-4);
  EXPECT_LT(MaxAbsoluteDifference(a.flow_confidence, b.flow_confidence), 1e-3);
}

TEST(PointMVSNet, BatchingDoesNotChangeTheResult) {
  NetworkConfig config;
  config.num_depth_planes = 16;
  PointMVSNet model(config);
  model->Initialize(4);
  model->eval();
  torch::NoGradGuard no_grad;
  const research::PlaneScene first = SmallScene(),
                             second = research::RenderPlaneScene(128, 96, 3.0, {{0.1, 0.0}, {0.0, -0.1}, {-0.1, 0.05}});
  auto prepare = [](const research::PlaneScene& scene) {
    std::vector<PreparedView> views{PrepareView(scene.reference, -1, torch::kCPU)};
    for (const InputView& source : scene.sources) views.push_back(PrepareView(source, -1, torch::kCPU));
    return views;
  };
  RunSettings settings;
  const torch::Tensor alone = model->forward(BatchInput({prepare(second)}, {1.5}, {5.0}), settings).final_stage().depth;
  const torch::Tensor together =
      model->forward(BatchInput({prepare(first), prepare(second)}, {2.0, 1.5}, {6.0, 5.0}), settings)
          .final_stage()
          .depth;
  // The same to rounding: matrix products over more rows may round differently, and a rounding-level change
  // can swap a nearly tied neighbour of the kNN at a pixel or two.
  const torch::Tensor difference = (together[1] - alone[0]).abs();
  EXPECT_LT(difference.max().item<double>(), 1e-3);
  EXPECT_LE(difference.gt(1e-4).sum().item<int64_t>(), alone[0].numel() / 500);
}

TEST(DepthEstimatorOptions, BFloat16IsResolvedForTheCpuAndOnlyWithTheFusedKernels) {
  DepthEstimatorOptions options;
  options.bfloat16 = 1;
  EXPECT_TRUE(options.UsesBFloat16());
  options.fused_kernels = false;  // the tensor path has no bfloat16 products
  EXPECT_FALSE(options.UsesBFloat16());
  options.fused_kernels = true;
  options.bfloat16 = 0;
  EXPECT_FALSE(options.UsesBFloat16());
  options.bfloat16 = -1;
  __builtin_cpu_init();
  EXPECT_EQ(options.UsesBFloat16(), __builtin_cpu_supports("avx512bf16") != 0);
  options.bfloat16 = 2;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

TEST(DepthEstimator, AnyImageSizeIsPaddedAndCroppedBack) {
  DepthEstimatorOptions options = SmallOptions();
  const auto estimator = DepthEstimator::CreateRandom(options, 5);
  const research::PlaneScene scene = SmallScene(100, 75);  // rounded to 104 x 72, padded to 128 x 128
  const DepthEstimate estimate = estimator->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  EXPECT_EQ(estimate.width, 52);
  EXPECT_EQ(estimate.height, 36);
  for (float d : estimate.depth) ASSERT_TRUE(std::isfinite(d));
  // max_image_size scales the network input down; the maps follow.
  options.max_image_size = 64;
  const DepthEstimate small =
      DepthEstimator::CreateRandom(options, 5)->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  EXPECT_EQ(small.width, 32);
  EXPECT_EQ(small.height, 24);
}

TEST(CoarseDownscale, SmallestPowerOfTwoUnderTheLimit) {
  EXPECT_EQ(CoarseDownscale(cv::Size(1280, 960), 0), 1);  // no limit
  EXPECT_EQ(CoarseDownscale(cv::Size(640, 480), 640), 1);
  EXPECT_EQ(CoarseDownscale(cv::Size(648, 480), 640), 2);
  EXPECT_EQ(CoarseDownscale(cv::Size(1280, 960), 640), 2);
  EXPECT_EQ(CoarseDownscale(cv::Size(1500, 2000), 640), 4);  // the longest side decides
}

// The coarse stage on decimated images: its grid is 1/16 of the input (coarse confidence constant over 8 x 8
// blocks of the half-resolution output), the iterations still give half-resolution maps, sizes whose
// decimation is not a multiple of 64 are padded for the coarse stage and cropped back, and the whole stays
// scale invariant.
TEST(DepthEstimator, CoarseStageOnDecimatedImages) {
  DepthEstimatorOptions full = SmallOptions(), limited = SmallOptions();
  limited.coarse_max_image_size = 64;
  // Padded to 192 x 128; decimated to 96 x 64, padded to 128 x 64 for the coarse stage, whose 16 x 8 grid is
  // cropped to the 12 x 8 cells of the full image.
  const research::PlaneScene scene = SmallScene(136, 104);
  const DepthEstimate a = DepthEstimator::CreateRandom(full, 6)->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  const auto estimator = DepthEstimator::CreateRandom(limited, 6);
  const DepthEstimate b = estimator->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  ASSERT_EQ(b.width, 68);
  ASSERT_EQ(b.height, 52);
  ASSERT_EQ(a.width, b.width);
  auto blocks_constant = [](const DepthEstimate& e, int block) {
    for (int r = 0; r < e.height; ++r)
      for (int c = 0; c < e.width; ++c)
        if (e.coarse_confidence[r * e.width + c] !=
            e.coarse_confidence[(r / block * block) * e.width + c / block * block])
          return false;
    return true;
  };
  EXPECT_TRUE(blocks_constant(a, 4));
  EXPECT_FALSE(blocks_constant(a, 8));
  EXPECT_TRUE(blocks_constant(b, 8));
  EXPECT_GT(MaxAbsoluteDifference(a.depth, b.depth), 1e-3);  // the coarse stage really saw other images
  for (float d : b.depth) {
    ASSERT_TRUE(std::isfinite(d));
    EXPECT_GT(d, 2.0 - 2 * (1.0 + 0.75 + 0.15) * 4.0 / 15);
    EXPECT_LT(d, 6.0 + 2 * (1.0 + 0.75 + 0.15) * 4.0 / 15);
  }
  const research::PlaneScene scaled = research::ScaleScene(scene, 1000.0);
  const DepthEstimate c = estimator->Estimate(scaled.reference, scaled.sources, 2000.0, 6000.0);
  EXPECT_LT(MaxRelativeDifference(b.depth, c.depth, 1000.0), 1e-4);
  limited.coarse_max_image_size = 32;
  EXPECT_THROW(limited.Check(), std::invalid_argument);
}

TEST(DepthEstimator, FoveatedInferenceRefinesOnlyTheRegion) {
  const research::PlaneScene scene = SmallScene();
  DepthEstimatorOptions options = SmallOptions();
  // One iteration at 1/4: every refined pixel then sees the same coarse input as in a full run.
  options.network.flow_scales = {0.25};
  options.network.flow_step_fractions = {0.75};
  options.foveation_tile_size = 8;
  const auto estimator = DepthEstimator::CreateRandom(options, 6);
  cv::Mat mask = cv::Mat::zeros(96, 128, CV_8U);
  mask(cv::Rect(0, 0, 32, 32)).setTo(255);
  const DepthEstimate full = estimator->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  const DepthEstimate foveated = estimator->Estimate(scene.reference, scene.sources, 2.0, 6.0, &mask);
  EXPECT_GT(foveated.PointsSaved(), 0);
  EXPECT_LT(foveated.points_refined, full.points_refined / 4);
  options.network.flow_scales = {};
  options.network.flow_step_fractions = {};
  const DepthEstimate coarse =
      DepthEstimator::CreateRandom(options, 6)->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  ASSERT_EQ(full.width, 32);
  ASSERT_EQ(coarse.width, 16);
  for (int r = 0; r < full.height; ++r)
    for (int c = 0; c < full.width; ++c) {
      if (r < 8 && c < 8) {  // inside the mask: refined exactly as in the full run
        EXPECT_NEAR(foveated.DepthAt(c, r), full.DepthAt(c, r), 1e-5 * full.DepthAt(c, r));
      } else {  // outside: the coarse depth, upsampled
        EXPECT_FLOAT_EQ(foveated.DepthAt(c, r), coarse.DepthAt(c / 2, r / 2));
      }
    }
  // Automatic region: low coarse confidence or depth edges.
  options = SmallOptions();
  options.foveation = FoveationMode::kAuto;
  options.foveation_confidence_threshold = 0.3;
  const DepthEstimate automatic =
      DepthEstimator::CreateRandom(options, 6)->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  EXPECT_LE(automatic.points_refined, automatic.points_full);
  for (float d : automatic.depth) ASSERT_TRUE(std::isfinite(d));
}

TEST(WeightsFile, RoundTripGivesTheSameDepth) {
  const std::string path = TempPath("roundtrip.weights");
  const auto original = DepthEstimator::CreateRandom(SmallOptions(), 8);
  original->SaveWeights(path);
  const auto loaded = DepthEstimator::Create(SmallOptions(), path);
  const research::PlaneScene scene = SmallScene();
  const DepthEstimate a = original->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  const DepthEstimate b = loaded->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  EXPECT_EQ(a.depth, b.depth);
  const WeightsFile file = ReadWeightsFile(path);
  EXPECT_EQ(file.version, kWeightsFileVersion);
  EXPECT_EQ(file.config.num_depth_planes, 16);
  std::filesystem::remove(path);
}

TEST(WeightsFile, TheOcclusionHandlingTheWeightsWereTrainedWithIsTheDefault) {
  const std::string path = TempPath("drop.weights");
  DepthEstimatorOptions trained = SmallOptions();
  trained.drop_worst_sources = 1;
  DepthEstimator::CreateRandom(trained, 9)->SaveWeights(path);
  EXPECT_EQ(ReadWeightsFile(path).config.drop_worst_sources, 1);
  DepthEstimatorOptions as_trained = SmallOptions(), overridden = SmallOptions();
  ASSERT_EQ(as_trained.drop_worst_sources, -1);
  overridden.drop_worst_sources = 0;
  const auto a = DepthEstimator::Create(as_trained, path), b = DepthEstimator::Create(overridden, path);
  EXPECT_EQ(a->options().network.drop_worst_sources, 1);
  EXPECT_EQ(b->options().network.drop_worst_sources, 0);
  // Four views, so that the worst source is left out where three are visible: other maps.
  const research::PlaneScene scene = SmallScene();
  ASSERT_GE(scene.sources.size(), 3u);
  EXPECT_NE(a->Estimate(scene.reference, scene.sources, 2.0, 6.0).depth,
            b->Estimate(scene.reference, scene.sources, 2.0, 6.0).depth);
  std::filesystem::remove(path);
  // Weights written before the option existed have no such key: the plain variance.
  NetworkConfig config = NetworkConfig::FromText("num_depth_planes=16\n", "old.weights");
  EXPECT_EQ(config.drop_worst_sources, 0);
  config.drop_worst_sources = -1;
  EXPECT_THROW(config.Check(), std::invalid_argument);
}

TEST(WeightsFile, LoadingNamesEveryMismatch) {
  const std::string path = TempPath("mismatch.weights");
  NetworkConfig config;
  PointMVSNet model(config);
  WeightsFile file;
  file.config = config;
  file.tensors = ModuleTensors(*model);
  // One tensor with the wrong shape, one missing, one unexpected.
  file.tensors[0].second = torch::zeros({3});
  const std::string missing = file.tensors[1].first;
  file.tensors.erase(file.tensors.begin() + 1);
  file.tensors.emplace_back("model/extra.weight", torch::zeros({2}));
  WriteWeightsFile(path, file);
  try {
    DepthEstimator::Create(SmallOptions(), path);
    FAIL() << "loading mismatched weights must throw";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("has shape [3]"), std::string::npos) << message;
    EXPECT_NE(message.find("missing tensor '" + missing + "'"), std::string::npos) << message;
    EXPECT_NE(message.find("unexpected tensor 'model/extra.weight'"), std::string::npos) << message;
  }
  // Not a weights file / truncated.
  { std::ofstream(path) << "hello\n"; }
  EXPECT_THROW(ReadWeightsFile(path), std::runtime_error);
  file.tensors.pop_back();
  WriteWeightsFile(path, file);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 100);
  try {
    ReadWeightsFile(path);
    FAIL() << "a truncated file must throw";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("truncated"), std::string::npos) << error.what();
  }
  std::filesystem::remove(path);
}

TEST(WeightsFile, AGroupCorrelationNetworkStartsFromVarianceWeightsWhereTheyFit) {
  NetworkConfig variance;
  variance.num_depth_planes = 16;
  NetworkConfig correlation = variance;
  correlation.coarse_cost = CoarseCost::kGroupCorrelation;
  correlation.correlation_groups = 8;
  EXPECT_FALSE(correlation.SameArchitecture(variance));
  const NetworkConfig back = NetworkConfig::FromText(correlation.ToText(), "test");
  EXPECT_TRUE(back.SameArchitecture(correlation));
  EXPECT_EQ(back.correlation_groups, 8);
  EXPECT_EQ(variance.ToText().find("coarse_cost"), std::string::npos);  // old files' text unchanged
  EXPECT_THROW(NetworkConfig::FromText("coarse_cost=ssd\n", "x.weights"), std::runtime_error);
  EXPECT_THROW(NetworkConfig::FromText("coarse_cost=group_correlation\ncorrelation_groups=5\n", "x.weights"),
               std::runtime_error);

  torch::manual_seed(4);
  PointMVSNet source(variance), target(correlation);
  WeightsFile file;
  file.config = variance;
  file.tensors = ModuleTensors(*source);
  EXPECT_THROW(LoadModuleTensors(file, *target, "variance.weights"), std::runtime_error);
  std::vector<std::string> left_out;
  LoadModuleTensors(file, *target, "variance.weights", &left_out);
  // Only the two first layers of the volume U-Net see the cost's channels.
  ASSERT_EQ(left_out.size(), 2u);
  for (const std::string& line : left_out) EXPECT_NE(line.find("model/volume_unet.conv"), std::string::npos) << line;
  for (const auto& [name, tensor] : ModuleTensors(*target)) {
    const torch::Tensor* loaded = file.Find(name);
    ASSERT_NE(loaded, nullptr) << name;
    if (loaded->sizes() == tensor.sizes()) EXPECT_TRUE(loaded->equal(tensor)) << name;
  }

  // The correlation network runs end to end and its weights file says what it is.
  const std::string path = TempPath("correlation.weights");
  WeightsFile saved;
  saved.config = correlation;
  saved.tensors = ModuleTensors(*target);
  WriteWeightsFile(path, saved);
  const auto estimator = DepthEstimator::Create(SmallOptions(), path);
  EXPECT_EQ(estimator->options().network.coarse_cost, CoarseCost::kGroupCorrelation);
  const research::PlaneScene scene = SmallScene();
  const DepthEstimate estimate = estimator->Estimate(scene.reference, scene.sources, 2.0, 6.0);
  for (float d : estimate.depth) ASSERT_TRUE(std::isfinite(d));
  std::filesystem::remove(path);
}

TEST(WeightsFile, FlippedBytesInTheTensorsAreAnErrorNamingTheFile) {
  const std::string path = TempPath("flipped.weights");
  DepthEstimator::CreateRandom(SmallOptions(), 12)->SaveWeights(path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_NE(bytes.find(std::string(kTensorsSha256Key) + "="), std::string::npos);
  EXPECT_NO_THROW(ReadWeightsFile(path));
  std::string flipped = bytes;
  for (size_t k = 0; k < 4; ++k) flipped[flipped.size() - 1000 - 97 * k] ^= 0x5a;  // inside the last tensors' data
  { std::ofstream(path, std::ios::binary) << flipped; }
  try {
    ReadWeightsFile(path);
    FAIL() << "flipped bytes must not load";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("the file is damaged"), std::string::npos) << message;
  }
  // A file written before the digest existed has none and still loads.
  const size_t key = bytes.find(std::string(kTensorsSha256Key) + "=");
  std::string old_file = bytes;
  old_file.erase(key, bytes.find('\n', key) + 1 - key);
  { std::ofstream(path, std::ios::binary) << old_file; }
  EXPECT_NO_THROW(ReadWeightsFile(path));
  std::filesystem::remove(path);
}

// Inputs found by fuzzing the weights file's parser (tests/fuzz/corpus/weights_file/crash-*): each was another
// exception than std::runtime_error, undefined behaviour, or a tensor allocated before its data were checked.
TEST(WeightsFile, MalformedNumbersAndHugeShapesAreErrorsNamingTheFile) {
  const std::string path = TempPath("malformed.weights");
  WeightsFile file;
  file.tensors = {{"model/w", torch::ones({2, 3})}};
  WriteWeightsFile(path, file);
  std::ifstream in(path, std::ios::binary);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto error_of = [&path](const std::string& bytes) -> std::string {
    { std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes; }
    try {
      ReadWeightsFile(path);
    } catch (const std::runtime_error& error) {
      EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
      return error.what();
    }
    ADD_FAILURE() << "no std::runtime_error for:\n" << bytes;
    return "";
  };
  const auto replaced = [&good](const std::string& from, const std::string& to) {
    std::string bytes = good;
    const size_t at = bytes.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? bytes : bytes.replace(at, from.size(), to);
  };
  EXPECT_NE(error_of(replaced("version=1\n", "version=x\n")).find("bad version line"), std::string::npos);
  EXPECT_NE(error_of(replaced("tensors=1\n", "tensors=x\n")).find("bad tensor count"), std::string::npos);
  EXPECT_NE(error_of(replaced("drop_worst_sources=0\n", "drop_worst_sources=99999999999999999999\n"))
                .find("bad value '99999999999999999999' for configuration key 'drop_worst_sources'"),
            std::string::npos);
  EXPECT_NE(error_of(replaced("knn_window=5\n", "knn_window=1000000001\n")).find("knn_window"), std::string::npos);
  // Shapes far larger than the file: [1e5, 1e5, 1e5] floats (4 PB), and one whose size overflows 64 bits.
  EXPECT_NE(error_of(replaced("model/w float32 2 2 3\n", "model/w float32 3 100000 100000 100000\n"))
                .find("truncated in the data of tensor 'model/w'"),
            std::string::npos);
  EXPECT_NE(error_of(replaced("model/w float32 2 2 3\n", "model/w float32 3 4294967296 4294967296 1\n"))
                .find("truncated in the data of tensor 'model/w'"),
            std::string::npos);
  std::filesystem::remove(path);
}

TEST(NetworkConfig, TextRoundTripAndChecks) {
  NetworkConfig config;
  config.num_depth_planes = 48;
  config.flow_scales = {0.125, 0.25, 0.5, 1.0};
  config.flow_step_fractions = {1.0, 0.75, 0.15, 0.1};
  config.depth_spacing = DepthSpacing::kInverse;
  const NetworkConfig back = NetworkConfig::FromText(config.ToText(), "test");
  EXPECT_EQ(back.ToText(), config.ToText());
  NetworkConfig bad = config;
  bad.num_depth_planes = 20;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  bad = config;
  bad.flow_scales = {0.25, 0.125, 0.5, 1.0};
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  EXPECT_THROW(NetworkConfig::FromText("num_depth_planes=abc\n", "x.weights"), std::runtime_error);
  // NaN passed every comparison of the check.
  EXPECT_THROW(NetworkConfig::FromText("flow_scales=0.125,nan,0.5\n", "x.weights"), std::runtime_error);
  EXPECT_THROW(NetworkConfig::FromText("flow_step_fractions=1,inf,0.15\n", "x.weights"), std::runtime_error);
}

}  // namespace
}  // namespace mvs
