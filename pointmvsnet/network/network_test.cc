// SPDX-License-Identifier: BSD-3-Clause
// Geometry and building blocks of the network: plane-sweep variance, projection, restricted kNN, EdgeConv.
#include "pointmvsnet/network/coarse_depth.h"
#include "pointmvsnet/network/point_flow.h"
#include "pointmvsnet/network/view_geometry.h"
#include "pointmvsnet/research/plane_scene.h"

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <random>

namespace mvs {
namespace {

CameraBatch ToCamera(const InputView& view) {
  CameraBatch camera;
  auto matrix = [](const Eigen::Matrix3d& m) {
    torch::Tensor t = torch::empty({1, 3, 3}, torch::kFloat64);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t[0][r][c] = m(r, c);
    return t;
  };
  camera.K = matrix(view.K);
  camera.R = matrix(view.R);
  camera.t = torch::tensor({view.t.x(), view.t.y(), view.t.z()}, torch::kFloat64).view({1, 3});
  camera.extent =
      torch::tensor({static_cast<float>(view.image.cols), static_cast<float>(view.image.rows)}).view({1, 2});
  return camera;
}

torch::Tensor ToTensor(const cv::Mat& bgr) {
  cv::Mat values;
  bgr.convertTo(values, CV_32F, 1.0 / 255);
  return torch::from_blob(values.data, {values.rows, values.cols, 3}, torch::kFloat32)
      .permute({2, 0, 1})
      .unsqueeze(0)
      .clone();
}

// A plane at depth 10 seen by a reference and four sources, as images and cameras, with 33 planes over
// [6, 14]: the true depth is plane 16, and a plane step moves the sources by ~0.7 px.
struct PlaneSweepViews {
  std::vector<torch::Tensor> images;  // [0] = reference, (1, 3, 128, 160)
  std::vector<CameraBatch> cameras;
  torch::Tensor planes;
};

PlaneSweepViews RenderPlaneSweepViews() {
  const research::PlaneScene scene =
      research::RenderPlaneScene(160, 128, 10.0, {{0.15, 0.0}, {-0.15, 0.02}, {0.0, 0.15}, {0.03, -0.15}});
  PlaneSweepViews views{{ToTensor(scene.reference.image)}, {ToCamera(scene.reference)}, torch::Tensor()};
  for (const InputView& source : scene.sources) {
    views.images.push_back(ToTensor(source.image));
    views.cameras.push_back(ToCamera(source));
  }
  views.planes = DepthPlanes(torch::tensor({6.0}, torch::kFloat64), torch::tensor({14.0}, torch::kFloat64), 33,
                             DepthSpacing::kLinear);
  return views;
}

TEST(PlaneSweep, VarianceOfRawIntensitiesIsLowestAtTheTrueDepth) {
  const PlaneSweepViews views = RenderPlaneSweepViews();
  const std::vector<torch::Tensor>& images = views.images;
  const std::vector<CameraBatch>& cameras = views.cameras;
  const torch::Tensor& planes = views.planes;
  const torch::Tensor cost = WarpedVarianceVolume(images, cameras, planes, 1.0, true).mean(1);  // (1, D, h, w)
  const torch::Tensor best = cost.argmin(1).squeeze(0);                                         // (h, w)
  const int margin = 12;  // pixels whose sources fall outside the images have fewer views
  const torch::Tensor inner =
      best.index({torch::indexing::Slice(margin, -margin), torch::indexing::Slice(margin, -margin)});
  const double exact = (inner == 16).to(torch::kFloat32).mean().item<double>();
  const double within_one = ((inner - 16).abs() <= 1).to(torch::kFloat32).mean().item<double>();
  EXPECT_GT(exact, 0.9);
  EXPECT_GT(within_one, 0.97);
}

// Zero-mean 3x3 grey patches as 9 feature channels: their correlation per group of 3 is an NCC of a row.
std::vector<torch::Tensor> PatchFeatures(const std::vector<torch::Tensor>& images) {
  std::vector<torch::Tensor> features;
  for (const torch::Tensor& image : images) {
    const torch::Tensor grey = image.mean(1, /*keepdim=*/true);
    torch::Tensor patches = torch::nn::functional::unfold(
        grey, torch::nn::functional::UnfoldFuncOptions({3, 3}).padding(1));  // (1, 9, h*w)
    patches = patches - patches.mean(1, true);
    features.push_back(patches.view({1, 9, image.size(2), image.size(3)}));
  }
  return features;
}

TEST(GroupCorrelation, IsHighestAtTheTrueDepthAndACosine) {
  const PlaneSweepViews views = RenderPlaneSweepViews();
  const torch::Tensor volume =
      WarpedCorrelationVolume(PatchFeatures(views.images), views.cameras, views.planes, 1.0, 3);
  ASSERT_EQ(volume.sizes(), (std::vector<int64_t>{1, 3, 33, 128, 160}));
  EXPECT_LE(volume.abs().max().item<double>(), 1.0 + 1e-5);
  const torch::Tensor best = volume.mean(1).argmax(1).squeeze(0);
  using torch::indexing::Slice;
  const torch::Tensor inner = best.index({Slice(12, -12), Slice(12, -12)});
  EXPECT_GT(((inner - 16).abs() <= 1).to(torch::kFloat32).mean().item<double>(), 0.95);
  // The true plane matches well; a plane 8 steps off (~6 px) does not.
  const torch::Tensor at_truth = volume.select(2, 16).mean(1).index({0, Slice(12, -12), Slice(12, -12)});
  const torch::Tensor off = volume.select(2, 24).mean(1).index({0, Slice(12, -12), Slice(12, -12)});
  EXPECT_GT(at_truth.median().item<double>(), 0.7);  // bilinear samples of 3-pixel rows
  EXPECT_LT(off.median().item<double>(), 0.5);
  // Scaling one source's features changes nothing: the cost is blind to the features' scale.
  std::vector<torch::Tensor> scaled = PatchFeatures(views.images);
  scaled[2] = scaled[2] * 7.0;
  EXPECT_TRUE(
      torch::allclose(WarpedCorrelationVolume(scaled, views.cameras, views.planes, 1.0, 3), volume, 1e-4, 1e-5));
  EXPECT_THROW(WarpedCorrelationVolume(scaled, views.cameras, views.planes, 1.0, 4), std::invalid_argument);
}

TEST(GroupCorrelation, LeavingOutTheLeastCorrelatedSourceToleratesAnOccludedSource) {
  PlaneSweepViews views = RenderPlaneSweepViews();
  torch::manual_seed(3);
  const int64_t half = views.images[1].size(3) / 2;
  views.images[1].narrow(3, 0, half).copy_(torch::rand({1, 3, views.images[1].size(2), half}));
  auto exact_share = [&](int drop_worst_sources) {
    const torch::Tensor best =
        WarpedCorrelationVolume(PatchFeatures(views.images), views.cameras, views.planes, 1.0, 3, drop_worst_sources)
            .mean(1)
            .argmax(1)
            .squeeze(0);
    using torch::indexing::Slice;
    return (best.index({Slice(12, -12), Slice(12, half - 30)}) == 16).to(torch::kFloat32).mean().item<double>();
  };
  const double plain = exact_share(0), robust = exact_share(1);
  EXPECT_GT(robust, plain + 0.05) << plain << " " << robust;
  EXPECT_GT(robust, 0.8);
}

TEST(ViewGeometry, ProjectionAndUnprojectionAgreeWithEigen) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Matrix3d K_ref, K_src;
  K_ref << 500, 0, 321.5, 0, 510, 239.5, 0, 0, 1;
  K_src << 620, 0, 300.2, 0, 615, 250.7, 0, 0, 1;
  auto random_rotation = [&]() {
    return Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
  };
  InputView ref, src;
  ref.K = K_ref;
  ref.R = random_rotation();
  ref.t = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3;
  src.K = K_src;
  src.R = random_rotation();
  src.t = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3;
  ref.image = cv::Mat(480, 640, CV_8UC3);
  src.image = cv::Mat(480, 640, CV_8UC3);
  const CameraBatch ref_camera = ToCamera(ref), src_camera = ToCamera(src);

  const double scale = 0.25;
  const int row0 = 7, rows = 5, col0 = 11, cols = 6;
  const torch::Tensor rays = PixelRays(ref_camera.K, scale, row0, rows, col0, cols);  // (1, 3, 30)
  const torch::Tensor depths = torch::rand({1, 1, rows * cols}) * 10 + 5;
  torch::Tensor uv, z;
  ProjectPoints(rays * depths, RelativeTransform(ref_camera, src_camera), src_camera.K, &uv, &z);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int n = r * cols + c;
      const double d = depths[0][0][n].item<double>();
      const Eigen::Vector3d pixel((col0 + c) / scale, (row0 + r) / scale, 1.0);
      const Eigen::Vector3d ray = K_ref.inverse() * pixel;
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(rays[0][i][n].item<double>(), ray(i), 1e-6);
      const Eigen::Vector3d world = ref.R.transpose() * (d * ray - ref.t);
      const Eigen::Vector3d camera = src.R * world + src.t;
      const Eigen::Vector3d projected = K_src * camera;
      EXPECT_NEAR(uv[0][0][n].item<double>(), projected.x() / projected.z(), 2e-3);
      EXPECT_NEAR(uv[0][1][n].item<double>(), projected.y() / projected.z(), 2e-3);
      EXPECT_NEAR(z[0][0][n].item<double>(), projected.z(), 1e-4 * projected.z());
    }
  }
  // Points behind the source or outside its image are not visible.
  const torch::Tensor mask = VisibilityMask(torch::tensor({{{10.0f, -1.0f, 10.0f}, {10.0f, 10.0f, 10.0f}}}),
                                            torch::tensor({{{1.0f, 1.0f, -1.0f}}}), src_camera.extent);
  EXPECT_EQ(mask[0][0][0].item<float>(), 1.0f);
  EXPECT_EQ(mask[0][0][1].item<float>(), 0.0f);
  EXPECT_EQ(mask[0][0][2].item<float>(), 0.0f);
}

TEST(ViewGeometry, SampleMapUsesThePyramidPixelConvention) {
  // A map at 1/4 whose value is its column: image coordinate u samples u / 4.
  const torch::Tensor map = torch::arange(16, torch::kFloat32).view({1, 1, 1, 16}).expand({1, 1, 8, 16}).contiguous();
  const torch::Tensor uv = torch::tensor({{{0.0f, 6.0f, 30.0f}, {4.0f, 4.0f, 8.0f}}});
  const torch::Tensor sampled = SampleMap(map, uv, 0.25);
  EXPECT_NEAR(sampled[0][0][0].item<float>(), 0.0f, 1e-5);
  EXPECT_NEAR(sampled[0][0][1].item<float>(), 1.5f, 1e-5);
  EXPECT_NEAR(sampled[0][0][2].item<float>(), 7.5f, 1e-5);
}

TEST(VarianceAccumulator, InvisibleSamplesDoNotCount) {
  VarianceAccumulator aware(true), plain(false);
  const torch::Tensor a = torch::tensor({{{1.0f, 2.0f}}}), b = torch::tensor({{{3.0f, 0.0f}}});
  const torch::Tensor visible = torch::tensor({{{1.0f, 0.0f}}});
  aware.Add(a, torch::Tensor());
  aware.Add(b, visible);
  plain.Add(a, torch::Tensor());
  plain.Add(b, visible);
  EXPECT_NEAR(aware.Variance()[0][0][0].item<float>(), 1.0f, 1e-6);  // var(1, 3)
  EXPECT_NEAR(aware.Variance()[0][0][1].item<float>(), 0.0f, 1e-6);  // only the reference
  EXPECT_NEAR(plain.Variance()[0][0][1].item<float>(), 1.0f, 1e-6);  // var(2, 0): the zero pollutes it
}

TEST(VarianceAccumulator, LeavesOutTheWorstMatchingSourceWhileTwoRemain) {
  // Two channels, two samples. Reference (0, 0) and (0, 0); three sources.
  const torch::Tensor reference = torch::zeros({1, 2, 2});
  const torch::Tensor s1 = torch::tensor({{{1.0f, 1.0f}, {1.0f, 1.0f}}});
  const torch::Tensor s2 = torch::tensor({{{-1.0f, 2.0f}, {-1.0f, 2.0f}}});
  const torch::Tensor s3 = torch::tensor({{{9.0f, 3.0f}, {9.0f, 3.0f}}});  // sample 0: far off, as if occluded
  const torch::Tensor all = torch::ones({1, 1, 2}), not_s3_in_1 = torch::tensor({{{1.0f, 0.0f}}});
  VarianceAccumulator robust(true, 1), plain(true), expected_0(true), expected_1(true);
  robust.Add(reference, torch::Tensor());
  robust.Add(s1, all);
  robust.Add(s2, all);
  robust.Add(s3, not_s3_in_1);
  plain.Add(reference, torch::Tensor());
  plain.Add(s1, all);
  plain.Add(s2, all);
  plain.Add(s3, not_s3_in_1);
  // Sample 0: s3 differs most from the reference (mean squared difference 45 against 1 and 2.5) and goes.
  for (const torch::Tensor& f : {reference, s1, s2}) expected_0.Add(f, torch::Tensor());
  const torch::Tensor variance = robust.Variance();
  for (int c = 0; c < 2; ++c) {
    EXPECT_NEAR(variance[0][c][0].item<float>(), expected_0.Variance()[0][c][0].item<float>(), 1e-5);
    // Sample 1: s3 is invisible there, so only two visible sources remain and both count.
    EXPECT_NEAR(variance[0][c][1].item<float>(), plain.Variance()[0][c][1].item<float>(), 1e-5);
  }
  EXPECT_GT(plain.Variance()[0][0][0].item<float>(), 10 * variance[0][0][0].item<float>());
  // Two sources: nothing is left out.
  VarianceAccumulator two_robust(true, 1), two_plain(true);
  for (VarianceAccumulator* a : {&two_robust, &two_plain}) {
    a->Add(reference, torch::Tensor());
    a->Add(s1, all);
    a->Add(s3, all);
  }
  EXPECT_TRUE(torch::allclose(two_robust.Variance(), two_plain.Variance()));
  // Without visibility the option is off (the authors' form counts every view).
  VarianceAccumulator unaware(false, 1), unaware_plain(false);
  for (VarianceAccumulator* a : {&unaware, &unaware_plain})
    for (const torch::Tensor& f : {reference, s1, s2, s3}) a->Add(f, torch::Tensor());
  EXPECT_TRUE(torch::allclose(unaware.Variance(), unaware_plain.Variance()));
}

TEST(VarianceAccumulator, StreamsAtInferenceWithTheSameValuesAsUnderAutograd) {
  // Under autograd every view's samples are kept; at inference the worst source is tracked while streaming.
  torch::manual_seed(11);
  for (int num_sources = 1; num_sources <= 5; ++num_sources) {
    const torch::Tensor reference = torch::randn({2, 4, 300});
    const torch::Tensor padding = (torch::rand({2, 1, 300}) > 0.1).to(torch::kFloat32);
    std::vector<torch::Tensor> sources, masks;
    for (int s = 0; s < num_sources; ++s) {
      // Some sources far off in places (occluded), each invisible in ~30 % of the samples.
      sources.push_back(torch::randn({2, 4, 300}) * (1 + 4 * (torch::rand({2, 1, 300}) > 0.8).to(torch::kFloat32)));
      masks.push_back((torch::rand({2, 1, 300}) > 0.3).to(torch::kFloat32));
    }
    for (const bool reference_padded : {false, true}) {
      VarianceAccumulator stored(true, 1);
      stored.Add(reference, reference_padded ? padding : torch::Tensor());
      for (int s = 0; s < num_sources; ++s) stored.Add(sources[s], masks[s]);
      const torch::Tensor expected = stored.Variance();
      torch::NoGradGuard no_grad;
      VarianceAccumulator streaming(true, 1);
      streaming.Add(reference, reference_padded ? padding : torch::Tensor());
      for (int s = 0; s < num_sources; ++s) streaming.Add(sources[s], masks[s]);
      EXPECT_TRUE(torch::allclose(streaming.Variance(), expected, 1e-4, 1e-5))
          << num_sources << " sources, max difference " << (streaming.Variance() - expected).abs().max().item<float>();
    }
  }
  // With three or more sources the streamed variance leaves a source out somewhere: it is not the plain one.
  const torch::Tensor reference = torch::zeros({1, 2, 2});
  const torch::Tensor s3 = torch::tensor({{{9.0f, 3.0f}, {9.0f, 3.0f}}});
  torch::NoGradGuard no_grad;
  VarianceAccumulator streaming(true, 1), plain(true);
  for (VarianceAccumulator* a : {&streaming, &plain}) {
    a->Add(reference, torch::Tensor());
    a->Add(torch::ones({1, 2, 2}), torch::ones({1, 1, 2}));
    a->Add(torch::full({1, 2, 2}, 2.0f), torch::ones({1, 1, 2}));
    a->Add(s3, torch::ones({1, 1, 2}));
  }
  // Left out: s3; the variance of (0, 1, 2) is 2/3 in both channels.
  EXPECT_TRUE(torch::allclose(streaming.Variance(), torch::full({1, 2, 2}, 2.0f / 3.0f), 1e-5, 1e-6));
  EXPECT_GT(plain.Variance()[0][0][0].item<float>(), 10.0f);
}

TEST(PlaneSweep, LeavingOutTheWorstSourceToleratesAnOccludedSource) {
  PlaneSweepViews views = RenderPlaneSweepViews();
  std::vector<torch::Tensor>& images = views.images;
  // An occluder in front of the plane fills the left half of source 1: another texture, not the plane's.
  torch::manual_seed(3);
  const int64_t half = images[1].size(3) / 2;
  images[1].narrow(3, 0, half).copy_(torch::rand({1, 3, images[1].size(2), half}));
  auto exact_share = [&](int drop_worst_sources) {
    const torch::Tensor cost =
        WarpedVarianceVolume(images, views.cameras, views.planes, 1.0, true, drop_worst_sources).mean(1);
    // Reference pixels whose surface source 1 sees through the occluder's area (its left half, margins off).
    const torch::Tensor best = cost.argmin(1).squeeze(0);
    using torch::indexing::Slice;
    const torch::Tensor occluded = best.index({Slice(12, -12), Slice(12, half - 30)});
    return (occluded == 16).to(torch::kFloat32).mean().item<double>();
  };
  const double plain = exact_share(0), robust = exact_share(1);
  EXPECT_GT(robust, 0.9);          // measured 0.96
  EXPECT_GT(robust, plain + 0.3);  // measured 0.47 for the plain variance
}

TEST(RestrictedKnn, EqualsBruteForceInsideTheWindow) {
  torch::manual_seed(5);
  const int P = 5, R = 7, C = 9, k = 16, window = 5, radius = 2;
  // Random coordinates, then coarse integer ones with many equal distances (ties go to the lower index).
  const torch::Tensor integer_coords = torch::randint(0, 2, {2, 3, P, R, C}).to(torch::kFloat32);
  for (const torch::Tensor& coords : {torch::rand({2, 3, P, R, C}), integer_coords}) {
    const torch::Tensor knn = RestrictedKnn(coords, k, window);  // (2, N, k)
    ASSERT_EQ(knn.size(1), P * R * C);
    ASSERT_EQ(knn.size(2), k);
    const auto c = coords.accessor<float, 5>();
    const auto n = knn.accessor<int64_t, 3>();
    for (int b = 0; b < 2; ++b) {
      for (int p = 0; p < P; ++p)
        for (int r = 0; r < R; ++r)
          for (int q = 0; q < C; ++q) {
            auto distance = [&](int p2, int r2, int q2) {
              double sum = 0;
              for (int i = 0; i < 3; ++i) sum += std::pow(c[b][i][p][r][q] - c[b][i][p2][r2][q2], 2);
              return sum;
            };
            std::vector<std::pair<double, int64_t>> brute;
            for (int p2 = std::max(0, p - radius); p2 <= std::min(P - 1, p + radius); ++p2)
              for (int r2 = std::max(0, r - radius); r2 <= std::min(R - 1, r + radius); ++r2)
                for (int q2 = std::max(0, q - radius); q2 <= std::min(C - 1, q + radius); ++q2)
                  brute.push_back({distance(p2, r2, q2), (static_cast<int64_t>(p2) * R + r2) * C + q2});
            std::sort(brute.begin(), brute.end());
            const int64_t point = (static_cast<int64_t>(p) * R + r) * C + q;
            std::vector<int64_t> expected, found;
            for (int j = 0; j < k; ++j) {
              expected.push_back(brute[j].second);
              found.push_back(n[b][point][j]);
            }
            EXPECT_EQ(found, expected) << "point " << point;
          }
    }
  }
}

TEST(EdgeConv, OutputDoesNotDependOnTheOrderOfNeighbours) {
  torch::manual_seed(7);
  for (bool with_center : {false, true}) {
    EdgeConv edge(12, 8, with_center, Normalization::kBatchNorm);
    InitializeWeights(*edge);
    {
      // Non-trivial running statistics, so that the folded eval path is exercised.
      torch::NoGradGuard no_grad;
      for (auto& item : edge->named_buffers()) {
        if (item.key().find("running_mean") != std::string::npos) item.value().uniform_(-0.5, 0.5);
        if (item.key().find("running_var") != std::string::npos) item.value().uniform_(0.5, 2.0);
      }
    }
    const torch::Tensor x = torch::randn({2, 12, 50});
    const torch::Tensor knn = torch::randint(0, 50, {2, 50, 6}, torch::kLong);
    const torch::Tensor permuted =
        knn.index({torch::indexing::Slice(), torch::indexing::Slice(), torch::tensor({3, 0, 5, 1, 4, 2})});
    for (bool training : {false, true}) {
      edge->train(training);
      torch::NoGradGuard no_grad;
      const torch::Tensor a = edge->forward(x, knn), b = edge->forward(x, permuted);
      EXPECT_EQ(a.size(1), with_center ? 16 : 8);
      EXPECT_TRUE(torch::allclose(a, b, 1e-5, 1e-5)) << "training " << training << " centre " << with_center;
    }
    // The folded, neighbour-by-neighbour eval path equals the plain formula with eval-mode batch norm.
    edge->eval();
    torch::NoGradGuard no_grad;
    auto bn = edge->named_modules()["bn"]->as<torch::nn::BatchNorm2d>();
    const torch::Tensor theta = edge->named_modules()["theta"]->as<torch::nn::Conv1d>()->forward(x);
    const torch::Tensor phi = edge->named_modules()["phi"]->as<torch::nn::Conv1d>()->forward(x);
    const torch::Tensor neighbours = phi.gather(2, knn.reshape({2, 1, -1}).expand({2, 8, 300})).view({2, 8, 50, 6});
    torch::Tensor e = neighbours - theta.unsqueeze(3);
    if (with_center) e = torch::cat({theta.unsqueeze(3).expand({2, 8, 50, 6}), e}, 1);
    const torch::Tensor expected = torch::relu(bn->forward(e)).mean(3);
    EXPECT_TRUE(torch::allclose(edge->forward(x, knn), expected, 1e-5, 1e-5));
    // Point-major, into a column block of a wider buffer: the same values, the other columns untouched.
    const torch::Tensor global = (knn + torch::arange(2, knn.options()).view({2, 1, 1}) * 50).reshape({100, 6});
    torch::Tensor buffer = torch::full({100, 40}, 7.0f);
    const int64_t channels = with_center ? 16 : 8;
    edge->ForwardPointMajor(x.permute({0, 2, 1}).reshape({100, 12}).contiguous(), global,
                            buffer.narrow(1, 5, channels));
    EXPECT_TRUE(torch::allclose(buffer.narrow(1, 5, channels), expected.permute({0, 2, 1}).reshape({100, channels}),
                                1e-5, 1e-5));
    EXPECT_TRUE(torch::all(buffer.narrow(1, 0, 5) == 7.0f).item<bool>());
    EXPECT_TRUE(torch::all(buffer.narrow(1, 5 + channels, 35 - channels) == 7.0f).item<bool>());
  }
}

// A PointFlow iteration on a 5-view plane scene, random weights with non-trivial batch-norm statistics: the CPU
// inference kernels (FusedVariance, point-major layers) give the module path's depth and confidence.
TEST(PointFlow, InferenceKernelsEqualTheModulePath) {
  torch::manual_seed(8);
  const PlaneSweepViews views = RenderPlaneSweepViews();  // 160 x 128
  PointFlow flow(16 + 32 + 64, 8, Normalization::kBatchNorm);
  InitializeWeights(*flow);
  torch::NoGradGuard no_grad;
  for (auto& item : flow->named_buffers()) {
    if (item.key().find("running_mean") != std::string::npos) item.value().uniform_(-0.3, 0.3);
    if (item.key().find("running_var") != std::string::npos) item.value().uniform_(0.5, 2.0);
  }
  flow->eval();
  FlowContext context;
  context.cameras = views.cameras;
  context.depth_min = torch::tensor({6.0}, torch::kFloat64);
  context.depth_max = torch::tensor({14.0}, torch::kFloat64);
  for (size_t v = 0; v < views.images.size(); ++v)
    context.pyramids.push_back(
        {torch::rand({1, 16, 64, 80}), torch::rand({1, 32, 32, 40}), torch::rand({1, 64, 16, 20})});
  const torch::Tensor depth = 10.0 + 0.3 * torch::randn({1, 1, 64, 80});
  const torch::Tensor interval = torch::full({1, 1, 64, 80}, 0.25f);
  for (int drop : {0, 1}) {
    FlowSettings settings;
    settings.drop_worst_sources = drop;
    settings.chunk_points = 8000;  // several tiles with halos
    ASSERT_TRUE(flow->UsesPointMajorKernels(depth, settings));
    const FlowResult fused = flow->forward(context, depth, interval, settings);
    settings.fused_kernels = false;
    ASSERT_FALSE(flow->UsesPointMajorKernels(depth, settings));
    const FlowResult reference = flow->forward(context, depth, interval, settings);
    EXPECT_GT((reference.depth - depth).abs().max().item<double>(), 0.01) << "the flow moves the depth";
    EXPECT_LT((fused.depth - reference.depth).abs().max().item<double>(), 1e-4) << "drop " << drop;
    EXPECT_LT((fused.confidence - reference.confidence).abs().max().item<double>(), 1e-4) << "drop " << drop;
    // bfloat16 products (8 significant bits): the depth stays within a small part of the step (0.25).
    settings.fused_kernels = true;
    settings.bfloat16 = true;
    const FlowResult rounded = flow->forward(context, depth, interval, settings);
    const torch::Tensor error = (rounded.depth - reference.depth).abs();
    EXPECT_LT(error.max().item<double>(), 0.01) << "drop " << drop;    // measured 0.0008
    EXPECT_LT(error.mean().item<double>(), 0.001) << "drop " << drop;  // measured 0.00014
  }
}

}  // namespace
}  // namespace mvs
