// SPDX-License-Identifier: BSD-3-Clause
// Plane sweep finds the depth of a textured fronto-parallel plane, off the planes' grid too, and gives no depth
// where nothing is textured.
#include "pointmvsnet/methods/plane_sweep_stereo.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstring>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <random>
#include <stdexcept>

namespace mvs {
namespace {

// The runs of a mask (CV_8U or CV_32F, nonzero = seen) whose seen pixels are a convex region: the reference the
// runs solved from the homography are checked against.
SeenRuns SeenRunsOfMask(const cv::Mat& seen) {
  if (seen.type() != CV_8U && seen.type() != CV_32F)
    throw std::invalid_argument("SeenRuns: mask must be CV_8U or CV_32F");
  SeenRuns runs;
  runs.width = seen.cols;
  runs.first.assign(seen.rows, seen.cols);
  runs.last.assign(seen.rows, -1);
  for (int r = 0; r < seen.rows; ++r) {
    const auto is_seen = [&](int c) {
      return seen.type() == CV_8U ? seen.ptr<uint8_t>(r)[c] != 0 : seen.ptr<float>(r)[c] != 0;
    };
    int first = 0, last = seen.cols - 1;
    while (first < seen.cols && !is_seen(first)) ++first;
    if (first == seen.cols) continue;
    while (!is_seen(last)) --last;
    runs.first[r] = first;
    runs.last[r] = last;
  }
  return runs;
}

cv::Mat Texture(int width, int height) {
  cv::Mat photo = cv::imread("/usr/share/doc/opencv-doc/examples/data/baboon.jpg");
  if (photo.empty()) {  // procedural fallback: smoothed noise
    photo = cv::Mat(256, 256, CV_8UC3);
    cv::randu(photo, 0, 255);
    cv::GaussianBlur(photo, photo, cv::Size(0, 0), 1.5);
  }
  cv::Mat texture;
  cv::resize(photo, texture, cv::Size(2 * width, 2 * height), 0, 0, cv::INTER_AREA);
  return texture;
}

// Views of the plane z = depth (reference frame) textured with `texture`, sources shifted by `baselines`.
std::vector<InputView> PlaneViews(const cv::Mat& texture, int width, int height, double depth,
                                  const std::vector<Eigen::Vector3d>& baselines) {
  Eigen::Matrix3d K;
  K << 1.1 * width, 0, width / 2.0 - 0.3, 0, 1.1 * width, height / 2.0 + 0.2, 0, 0, 1;
  Eigen::Matrix3d texture_to_reference = Eigen::Matrix3d::Identity();
  texture_to_reference(0, 2) = -width / 2.0;
  texture_to_reference(1, 2) = -height / 2.0;
  std::vector<InputView> views;
  for (const Eigen::Vector3d& t : baselines) {
    const Eigen::Matrix3d H = K * (Eigen::Matrix3d::Identity() + t * Eigen::RowVector3d(0, 0, 1) / depth) *
                              K.inverse() * texture_to_reference;
    cv::Mat M(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) M.at<double>(r, c) = H(r, c);
    InputView view;
    cv::warpPerspective(texture, view.image, M, cv::Size(width, height), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    view.K = K;
    view.t = t;
    views.push_back(view);
  }
  return views;
}

// What the sweep warped before 0.7.2: a mask of ones through H onto the reference, nearest pixel, zero where
// the point is behind the source (the third row of H not positive).
cv::Mat WarpedSeenMask(const cv::Matx33d& H, cv::Size source, cv::Size reference) {
  cv::Mat mask;
  cv::warpPerspective(cv::Mat::ones(source, CV_8U), mask, H, reference, cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT, 0);
  for (int r = 0; r < reference.height; ++r)
    for (int c = 0; c < reference.width; ++c)
      if (H(2, 0) * c + H(2, 1) * r + H(2, 2) <= 0) mask.at<uint8_t>(r, c) = 0;
  return mask;
}

// Masks of a source seen through homographies: a shift, a rotation with perspective, and a plane that is partly
// behind the source camera (its third row negative on part of the image, masked as the sweep does).
std::vector<cv::Mat> SeenMasks(cv::Size size) {
  std::vector<cv::Mat> masks;
  const std::vector<cv::Matx33d> homographies = {
      {1, 0, 7.5, 0, 1, -3.2, 0, 0, 1},
      {0.97, 0.12, -4, -0.1, 1.02, 6, 8e-4, -5e-4, 1},
      {1.1, 0.05, 2, 0.02, 0.9, 1, 0.0203, 0.0101, -0.9037},  // (no pixel on w = 0 exactly: OpenCV maps it to (0, 0))
  };
  for (const cv::Matx33d& H : homographies) masks.push_back(WarpedSeenMask(H, size, size));
  return masks;
}

TEST(SeenRuns, AWindowIsInsideExactlyWhenEveryPixelOfItIsSeen) {
  const cv::Size size(80, 60);
  int inside = 0, outside = 0;
  for (const cv::Mat& mask : SeenMasks(size)) {
    const SeenRuns runs = SeenRunsOfMask(mask);
    for (const int radius : {1, 3, 20}) {  // 20: 41x41, more pixels than the box mean's 0.999 tells apart
      for (int r = 0; r < size.height; ++r) {
        for (int c = 0; c < size.width; ++c) {
          bool all = true;
          for (int y = std::max(r - radius, 0); y <= std::min(r + radius, size.height - 1); ++y)
            for (int x = std::max(c - radius, 0); x <= std::min(c + radius, size.width - 1); ++x)
              all = all && mask.at<uint8_t>(y, x) != 0;
          ASSERT_EQ(runs.WindowInside(r, c, radius), all) << "radius " << radius << " at " << r << ", " << c;
          (all ? inside : outside) += 1;
        }
      }
    }
  }
  EXPECT_GT(inside, 5000);  // both answers are tested
  EXPECT_GT(outside, 5000);
  const SeenRuns none = SeenRunsOfMask(cv::Mat::zeros(size, CV_32F));
  EXPECT_FALSE(none.WindowInside(30, 40, 1));
  EXPECT_THROW(SeenRunsOfMask(cv::Mat::zeros(size, CV_64F)), std::invalid_argument);
}

// Without a mask: the runs solved from the homography are those of the mask warpPerspective warps (and the sweep
// masked behind the source), for shifts, turns, strong perspective, sources of another size, a plane partly behind
// the source and sources seen only in a sliver or not at all.
TEST(SeenRuns, FromTheHomographyAreThoseOfTheWarpedMask) {
  const cv::Size reference(160, 120);
  std::mt19937 random(5);
  std::uniform_real_distribution<double> unit(-1, 1);
  int partial = 0, empty_rows = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const cv::Size source = trial % 3 == 0 ? cv::Size(200, 90) : reference;
    cv::Matx33d H(1 + 0.2 * unit(random), 0.2 * unit(random), 120 * unit(random), 0.2 * unit(random),
                  1 + 0.2 * unit(random), 90 * unit(random), 0.004 * unit(random), 0.004 * unit(random),
                  trial % 10 == 0 ? 0.2 * unit(random) : 1 + 0.3 * unit(random));
    const SeenRuns expected = SeenRunsOfMask(WarpedSeenMask(H, source, reference));
    const SeenRuns solved = SeenRuns::FromHomography(H, source, reference);
    ASSERT_EQ(solved.width, expected.width);
    for (int r = 0; r < reference.height; ++r) {
      const bool none = expected.first[r] > expected.last[r];
      if (none) {
        ++empty_rows;
        EXPECT_GT(solved.first[r], solved.last[r]) << "trial " << trial << " row " << r;
        continue;
      }
      ASSERT_EQ(solved.first[r], expected.first[r]) << "trial " << trial << " row " << r;
      ASSERT_EQ(solved.last[r], expected.last[r]) << "trial " << trial << " row " << r;
      partial += expected.first[r] > 0 || expected.last[r] < reference.width - 1;
    }
  }
  EXPECT_GT(partial, 10000);  // rows cut by the source's edges
  EXPECT_GT(empty_rows, 1000);
}

TEST(SeenRuns, GiveTheMapsOfTheMasksBoxSumsForTheSweepsWindows) {
  const cv::Size size(160, 120);
  cv::Mat reference(size, CV_32F), warped(size, CV_32F);
  cv::randu(reference, 0, 255);
  cv::randu(warped, 0, 255);
  for (const cv::Mat& mask : SeenMasks(size)) {
    cv::Mat mask_float;
    mask.convertTo(mask_float, CV_32F);
    const SeenRuns runs = SeenRunsOfMask(mask);
    for (const int radius : {3, 9, 15}) {  // 31x31 = 961 pixels: the box mean's 0.999 still means every pixel
      const cv::Mat mean = WindowMean(reference, radius);
      const cv::Mat variance = WindowVariance(reference, mean, radius);
      const cv::Mat by_runs = WindowNccWhereSeen(reference, mean, variance, warped, runs, radius, -2.0f);
      const cv::Mat by_box = WindowNccWhereSeen(reference, mean, variance, warped, mask_float, radius, -2.0f);
      EXPECT_EQ(cv::norm(by_runs, by_box, cv::NORM_INF), 0) << "radius " << radius;
      EXPECT_GT(cv::countNonZero(by_runs == -2.0f), 0) << "radius " << radius;
    }
  }
}

// The sweep computes the pixel products once for all its windows: the maps must be WindowNcc's, bit for bit.
TEST(WindowNcc, FromSharedProductsIsTheSameBitForBit) {
  const cv::Size size(97, 61);
  cv::Mat reference(size, CV_32F), warped(size, CV_32F);
  cv::randu(reference, 0, 255);
  cv::randu(warped, 0, 255);
  warped(cv::Rect(0, 0, 20, 61)).setTo(0);  // a flat part, as outside a warp
  const cv::Mat warped_squared = warped.mul(warped), reference_times_warped = reference.mul(warped);
  for (const int radius : {1, 4, 13}) {
    const cv::Mat mean = WindowMean(reference, radius);
    const cv::Mat variance = WindowVariance(reference, mean, radius);
    const cv::Mat direct = WindowNcc(reference, mean, variance, warped, radius);
    const cv::Mat shared = WindowNccOfProducts(mean, variance, warped, warped_squared, reference_times_warped, radius);
    ASSERT_EQ(direct.size(), shared.size());
    EXPECT_EQ(std::memcmp(direct.data, shared.data, direct.total() * direct.elemSize()), 0) << "radius " << radius;
  }
}

TEST(PlaneSweepStereo, FindsTheDepthOfATexturedPlane) {
  const int width = 96, height = 72;
  const double depth = 4.37;  // between planes of the sweep
  const std::vector<InputView> views =
      PlaneViews(Texture(width, height), width, height, depth, {{0, 0, 0}, {0.9, 0, 0}, {-0.8, 0.15, 0}});
  PlaneSweepOptions options;
  options.num_planes = 32;
  options.window_radius = 3;      // 7x7; the default for 96 px would be 5x5
  options.inverse_depth = false;  // the planes' step below is in depth
  const PlaneSweepResult result = PlaneSweepStereo(views[0], {views[1], views[2]}, 3.0, 6.0, options);
  ASSERT_EQ(result.depth.size(), cv::Size(width, height));
  const double plane_step = 3.0 / 31;
  int good = 0, total = 0;
  for (int r = 8; r < height - 8; ++r)
    for (int c = 12; c < width - 12; ++c) {
      ++total;
      if (std::abs(result.depth.at<float>(r, c) - depth) < 0.5 * plane_step) ++good;
    }
  EXPECT_GT(good, 0.9 * total);
  EXPECT_GT(cv::mean(result.confidence)[0], 0.3);
  // The sub-plane fit beats the plane grid: the median error is under a third of a step.
  std::vector<float> errors;
  for (int r = 8; r < height - 8; ++r)
    for (int c = 12; c < width - 12; ++c) errors.push_back(std::abs(result.depth.at<float>(r, c) - depth));
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LT(errors[errors.size() / 2], plane_step / 3);
}

// The planes and the winner's rows run on OpenCV's threads; the maps must not depend on how many there are.
TEST(PlaneSweepStereo, GivesTheSameMapsOnOneThreadAndOnSeveral) {
  const int width = 96, height = 72;
  const std::vector<InputView> views =
      PlaneViews(Texture(width, height), width, height, 4.37, {{0, 0, 0}, {1.5, 0, 0}, {-0.8, 0.6, 0.3}});
  const int threads_before = cv::getNumThreads();
  std::vector<PlaneSweepResult> results;
  for (const int threads : {1, 4}) {
    cv::setNumThreads(threads);
    results.push_back(PlaneSweepStereo(views[0], {views[1], views[2]}, 3.0, 6.0));
  }
  cv::setNumThreads(threads_before);
  EXPECT_GT(cv::countNonZero(results[0].depth), width * height / 2);
  EXPECT_EQ(cv::norm(results[0].depth, results[1].depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(results[0].confidence, results[1].confidence, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(results[0].best_ncc, results[1].best_ncc, cv::NORM_INF), 0.0);
}

// Several windows in one pass share the warps: each result is exactly the sweep with that window alone.
TEST(PlaneSweepStereo, SeveralWindowsInOnePassGiveEachWindowsOwnMaps) {
  const int width = 96, height = 72;
  const std::vector<InputView> views =
      PlaneViews(Texture(width, height), width, height, 4.37, {{0, 0, 0}, {1.5, 0, 0}, {-0.8, 0.6, 0.3}});
  const std::vector<int> radii = {2, 4, 7};
  const std::vector<PlaneSweepResult> together =
      PlaneSweepStereoWindows(views[0], {views[1], views[2]}, 3.0, 6.0, PlaneSweepOptions(), radii);
  ASSERT_EQ(together.size(), radii.size());
  for (size_t k = 0; k < radii.size(); ++k) {
    PlaneSweepOptions alone;
    alone.window_radius = radii[k];
    const PlaneSweepResult single = PlaneSweepStereo(views[0], {views[1], views[2]}, 3.0, 6.0, alone);
    EXPECT_EQ(cv::norm(together[k].depth, single.depth, cv::NORM_INF), 0.0) << radii[k];
    EXPECT_EQ(cv::norm(together[k].confidence, single.confidence, cv::NORM_INF), 0.0) << radii[k];
    EXPECT_EQ(cv::norm(together[k].best_ncc, single.best_ncc, cv::NORM_INF), 0.0) << radii[k];
  }
  EXPECT_GT(cv::norm(together[0].depth, together[2].depth, cv::NORM_INF), 0.0) << "other windows, other maps";
  EXPECT_THROW(PlaneSweepStereoWindows(views[0], {views[1]}, 3.0, 6.0, PlaneSweepOptions(), {}), std::invalid_argument);
  EXPECT_THROW(PlaneSweepStereoWindows(views[0], {views[1]}, 3.0, 6.0, PlaneSweepOptions(), {0}),
               std::invalid_argument);
}

// A plane whose middle is nearly flat: winner-take-all over small windows scatters there, the semi-global
// aggregation carries the textured surround's depth in.
TEST(PlaneSweepStereo, SemiGlobalAggregationFillsAWeaklyTexturedPatch) {
  const int width = 96, height = 72;
  cv::Mat texture = Texture(width, height);
  const cv::Rect patch(texture.cols / 3, texture.rows / 3, texture.cols / 3, texture.rows / 3);
  cv::Mat weak;  // the photo at 4 % of its contrast: a grey level or two
  texture(patch).convertTo(weak, CV_8UC3, 0.04, 128 * (1 - 0.04));
  weak.copyTo(texture(patch));
  const double depth = 4.37;
  std::vector<InputView> views = PlaneViews(texture, width, height, depth, {{0, 0, 0}, {0.9, 0, 0}, {-0.8, 0.15, 0}});
  cv::RNG random(3);
  for (InputView& view : views) {  // each camera's own sensor noise, as strong as the patch's texture
    cv::Mat noisy;
    view.image.convertTo(noisy, CV_32FC3);
    cv::Mat noise(noisy.size(), noisy.type());
    random.fill(noise, cv::RNG::NORMAL, 0, 1.0);
    noisy += noise;
    noisy.convertTo(view.image, CV_8UC3);
  }
  PlaneSweepOptions options;
  options.num_planes = 32;
  options.window_radius = 2;
  options.min_texture_sigma = 0.5;
  const auto share_within = [&](const PlaneSweepResult& result) {
    int good = 0, total = 0;
    for (int r = height / 3 + 2; r < 2 * height / 3 - 2; ++r)
      for (int c = width / 3 + 2; c < 2 * width / 3 - 2; ++c)
        ++total, good += std::abs(result.depth.at<float>(r, c) - depth) < 0.05 * depth;
    return static_cast<double>(good) / total;
  };
  const double winner_take_all = share_within(PlaneSweepStereo(views[0], {views[1], views[2]}, 3.0, 6.0, options));
  options.semi_global = true;
  const PlaneSweepResult aggregated = PlaneSweepStereo(views[0], {views[1], views[2]}, 3.0, 6.0, options);
  // Measured: 0.63 and 0.78 of the patch's pixels within 5 %.
  EXPECT_LT(winner_take_all, 0.7);
  EXPECT_GT(share_within(aggregated), winner_take_all + 0.1);
  options.semi_global_options.num_paths = 5;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

// The planes are folded into the winners batch by batch as they are swept; holding every plane's maps and taking
// the winners after gives the same maps, for any batch size (the thread count sets it) and a plane count that is
// no multiple of it. The pass holds a small share of the volumes' bytes.
TEST(PlaneSweepStereo, FoldingThePlanesAsTheyAreSweptGivesTheMapsOfTheWholeVolume) {
  const int width = 96, height = 72;
  const std::vector<InputView> views =
      PlaneViews(Texture(width, height), width, height, 4.37, {{0, 0, 0}, {1.5, 0, 0}, {-0.8, 0.6, 0.3}});
  PlaneSweepOptions held;
  held.num_planes = 31;
  held.hold_cost_volumes = true;
  const std::vector<int> radii = {2, 5};
  const std::vector<PlaneSweepResult> whole =
      PlaneSweepStereoWindows(views[0], {views[1], views[2]}, 3.0, 6.0, held, radii);
  PlaneSweepOptions streamed = held;
  streamed.hold_cost_volumes = false;
  const int threads_before = cv::getNumThreads();
  for (const int threads : {1, 3}) {
    cv::setNumThreads(threads);
    const std::vector<PlaneSweepResult> folded =
        PlaneSweepStereoWindows(views[0], {views[1], views[2]}, 3.0, 6.0, streamed, radii);
    for (size_t k = 0; k < radii.size(); ++k) {
      EXPECT_GT(cv::countNonZero(folded[k].depth), width * height / 2);
      EXPECT_EQ(cv::norm(folded[k].depth, whole[k].depth, cv::NORM_INF), 0.0) << threads << " threads";
      EXPECT_EQ(cv::norm(folded[k].confidence, whole[k].confidence, cv::NORM_INF), 0.0) << threads << " threads";
      EXPECT_EQ(cv::norm(folded[k].best_ncc, whole[k].best_ncc, cv::NORM_INF), 0.0) << threads << " threads";
    }
  }
  cv::setNumThreads(threads_before);
  const cv::Size large(1920, 1080);
  PlaneSweepOptions network_planes;
  network_planes.num_planes = 96;
  const size_t volume = 96 * static_cast<size_t>(large.area()) * sizeof(float);
  EXPECT_LT(PlaneSweepPassBytes(large, network_planes, 3), 3 * volume / 4);
  network_planes.hold_cost_volumes = true;
  EXPECT_GE(PlaneSweepPassBytes(large, network_planes, 3), 3 * volume);
}

TEST(PlaneSweepStereo, TheDefaultWindowScalesWithTheImage) {
  const PlaneSweepOptions scaled;
  EXPECT_EQ(scaled.WindowRadiusFor(cv::Size(640, 480)), 9);  // 19x19
  EXPECT_EQ(scaled.WindowRadiusFor(cv::Size(480, 640)), 9);  // the longest side, either way round
  EXPECT_EQ(scaled.WindowRadiusFor(cv::Size(320, 240)), 4);  // 9x9
  EXPECT_EQ(scaled.WindowRadiusFor(cv::Size(1280, 960)), 19);
  EXPECT_EQ(scaled.WindowRadiusFor(cv::Size(96, 72)), 2);  // never below 5x5
  EXPECT_EQ(scaled.WindowDescription(), "windows of 3 % of the image's side");
  // The network's further sweep candidates (StereoOptions::extra_sweep_window_shares): 9x9 and 31x31 at 640 px,
  // 7x7 and 25x25 at 540.
  PlaneSweepOptions fine, wide;
  fine.window_share = 0.014;
  wide.window_share = 0.048;
  EXPECT_EQ(fine.WindowRadiusFor(cv::Size(640, 480)), 4);
  EXPECT_EQ(wide.WindowRadiusFor(cv::Size(640, 480)), 15);
  EXPECT_EQ(fine.WindowRadiusFor(cv::Size(540, 405)), 3);
  EXPECT_EQ(wide.WindowRadiusFor(cv::Size(540, 405)), 12);
  EXPECT_EQ(fine.WindowRadiusFor(cv::Size(128, 96)), 2);  // as the default one there: the runner sweeps once
  EXPECT_EQ(fine.WindowDescription(), "windows of 1.4 % of the image's side");
  for (const double bad : {0.0, -0.01, 0.5}) {
    fine.window_share = bad;
    EXPECT_THROW(fine.Check(), std::invalid_argument) << bad;
  }
  PlaneSweepOptions fixed;
  fixed.window_radius = 3;
  EXPECT_EQ(fixed.WindowRadiusFor(cv::Size(640, 480)), 3);
  EXPECT_EQ(fixed.WindowDescription(), "7x7 windows");
  fixed.window_radius = 0;
  EXPECT_THROW(fixed.Check(), std::invalid_argument);
  fixed.window_radius = -2;
  EXPECT_THROW(fixed.Check(), std::invalid_argument);
  EXPECT_NO_THROW(scaled.Check());
}

TEST(PlaneSweepStereo, FlatImagesGetNoDepthAndBadInputThrows) {
  InputView flat;
  flat.image = cv::Mat(40, 50, CV_8UC3, cv::Scalar(128, 128, 128));
  flat.K << 50, 0, 25, 0, 50, 20, 0, 0, 1;
  InputView source = flat;
  source.t = Eigen::Vector3d(0.2, 0, 0);
  const PlaneSweepResult result = PlaneSweepStereo(flat, {source}, 1.0, 3.0);
  EXPECT_EQ(cv::countNonZero(result.depth), 0);
  EXPECT_THROW(PlaneSweepStereo(flat, {}, 1.0, 3.0), std::invalid_argument);
  EXPECT_THROW(PlaneSweepStereo(flat, {source}, 3.0, 1.0), std::invalid_argument);
  EXPECT_EQ(PlaneSweepDepths(1.0, 2.0, PlaneSweepOptions{}).size(), 48u);
}

// By default the planes are even in 1 / depth (even disparity steps), nearest first, from depth_min to depth_max.
TEST(PlaneSweepStereo, PlanesAreEvenInInverseDepthByDefault) {
  const std::vector<double> inverse = PlaneSweepDepths(1.0, 4.0, PlaneSweepOptions{});
  ASSERT_EQ(inverse.size(), 48u);
  EXPECT_DOUBLE_EQ(inverse.front(), 1.0);
  EXPECT_DOUBLE_EQ(inverse.back(), 4.0);
  for (size_t i = 1; i < inverse.size(); ++i) {
    EXPECT_NEAR(1 / inverse[i - 1] - 1 / inverse[i], 0.75 / 47, 1e-12) << i;
  }
  PlaneSweepOptions even;
  even.inverse_depth = false;
  const std::vector<double> linear = PlaneSweepDepths(1.0, 4.0, even);
  for (size_t i = 1; i < linear.size(); ++i) EXPECT_NEAR(linear[i] - linear[i - 1], 3.0 / 47, 1e-12) << i;
}

}  // namespace
}  // namespace mvs
