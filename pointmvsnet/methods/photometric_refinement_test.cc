// SPDX-License-Identifier: BSD-3-Clause
// The NCC search brings a depth map that is off by up to 25 % back onto a textured plane, leaves alone what
// it cannot see a peak for (beyond its range, no texture, no depth), and works on a half-size estimate.
#include "pointmvsnet/methods/photometric_refinement.h"

#include "pointmvsnet/methods/plane_sweep_method.h"
#include "pointmvsnet/research/plane_scene.h"

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <vector>

namespace mvs {
namespace {

constexpr double kPlaneDepth = 4.0;

research::PlaneScene Scene() {
  return research::RenderPlaneScene(160, 120, kPlaneDepth, {{0.25, 0.0}, {-0.2, 0.1}, {0.0, -0.22}});
}

InputView Full(const InputView& view) { return ViewAtSize(view, view.image.size()); }

std::vector<InputView> Sources(const research::PlaneScene& scene) {
  std::vector<InputView> sources;
  for (const InputView& source : scene.sources) sources.push_back(Full(source));
  return sources;
}

// Share of the pixels of the inner region (away from the borders no window fits) within `tolerance` of the plane.
double ShareOnPlane(const cv::Mat& depth, double tolerance) {
  int inside = 0, total = 0;
  for (int r = 10; r < depth.rows - 10; ++r)
    for (int c = 10; c < depth.cols - 10; ++c) {
      ++total;
      inside += std::abs(depth.at<float>(r, c) / kPlaneDepth - 1) <= tolerance;
    }
  return static_cast<double>(inside) / total;
}

// The share of `depth` refined with `options` that ends within `tolerance` of the plane.
double RefinedShareOnPlane(const research::PlaneScene& scene, const cv::Mat& depth,
                           const PhotometricRefinementOptions& options, double tolerance) {
  return ShareOnPlane(RefineDepthPhotometrically(Full(scene.reference), Sources(scene), depth, options).depth,
                      tolerance);
}

PhotometricRefinementOptions TwoRounds() {
  PhotometricRefinementOptions options;
  options.rounds = 2;
  return options;
}

TEST(PhotometricRefinement, BringsDepthsWithinItsRangeBackOntoThePlane) {
  const research::PlaneScene scene = Scene();
  cv::Mat depth(scene.reference.image.size(), CV_32F);
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) depth.at<float>(r, c) = kPlaneDepth * (c < depth.cols / 2 ? 1.25 : 0.8);
  ASSERT_EQ(ShareOnPlane(depth, 0.01), 0.0);
  PhotometricRefinementOptions options = TwoRounds();
  // The blurred first-round shape straddles the input's step for 2 sigma on each side, and there windows follow a
  // slope the plane does not have: 87 % come onto the plane with it, against over 90 % without.
  EXPECT_GT(RefinedShareOnPlane(scene, depth, options, 0.005), 0.8);
  options.first_shape_sigma = 0;
  const PhotometricRefinementResult result =
      RefineDepthPhotometrically(Full(scene.reference), Sources(scene), depth, options);
  EXPECT_GT(ShareOnPlane(result.depth, 0.005), 0.9);
  EXPECT_GT(result.changed_fraction, 0.9);
  EXPECT_GT(cv::mean(result.best_ncc)[0], 0.8);
}

// The hypotheses of a round run on OpenCV's threads; the refined map must not depend on how many there are.
TEST(PhotometricRefinement, GivesTheSameMapOnOneThreadAndOnSeveral) {
  const research::PlaneScene scene = Scene();
  cv::Mat depth(scene.reference.image.size(), CV_32F);
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) depth.at<float>(r, c) = kPlaneDepth * (1.1 + 0.1 * std::sin(0.1 * c + r));
  const int threads_before = cv::getNumThreads();
  std::vector<PhotometricRefinementResult> results;
  for (const int threads : {1, 4}) {
    cv::setNumThreads(threads);
    results.push_back(RefineDepthPhotometrically(Full(scene.reference), Sources(scene), depth, TwoRounds()));
  }
  cv::setNumThreads(threads_before);
  EXPECT_GT(results[0].changed_fraction, 0.5);
  EXPECT_EQ(cv::norm(results[0].depth, results[1].depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(results[0].best_ncc, results[1].best_ncc, cv::NORM_INF), 0.0);
  EXPECT_EQ(results[0].changed_fraction, results[1].changed_fraction);
  EXPECT_EQ(results[0].dropped_fraction, results[1].dropped_fraction);
}

TEST(PhotometricRefinement, KeepsDepthsItFindsNoPeakFor) {
  const research::PlaneScene scene = Scene();
  // Twice the depth: beyond the first round's 40 %. The mean NCC over the searched depths still peaks by chance
  // (0.2 - 0.6 on this texture), but nowhere near the plane's 0.9: a strict min_ncc keeps the depth.
  const cv::Mat far_off(scene.reference.image.size(), CV_32F, cv::Scalar(kPlaneDepth * 2.0));
  PhotometricRefinementOptions strict = TwoRounds();
  strict.min_ncc = 0.8;
  strict.drop_unconfirmed = 0;
  const PhotometricRefinementResult result =
      RefineDepthPhotometrically(Full(scene.reference), Sources(scene), far_off, strict);
  EXPECT_LT(result.changed_fraction, 0.02);
  const PhotometricRefinementResult loose =
      RefineDepthPhotometrically(Full(scene.reference), Sources(scene), far_off, TwoRounds());
  EXPECT_LT(ShareOnPlane(loose.depth, 0.05), 0.01);  // nothing comes onto the plane from beyond the range

  // No texture: every view flat grey.
  research::PlaneScene flat = scene;
  flat.reference.image.setTo(cv::Scalar(128, 128, 128));
  for (InputView& source : flat.sources) source.image.setTo(cv::Scalar(128, 128, 128));
  const cv::Mat near(scene.reference.image.size(), CV_32F, cv::Scalar(kPlaneDepth * 1.03));
  PhotometricRefinementOptions keep = TwoRounds();
  keep.drop_unconfirmed = 0;
  const PhotometricRefinementResult untextured =
      RefineDepthPhotometrically(Full(flat.reference), Sources(flat), near, keep);
  EXPECT_EQ(untextured.changed_fraction, 0.0);
  EXPECT_EQ(cv::norm(untextured.depth, near, cv::NORM_INF), 0.0);
}

// A move beyond gain_free_range must raise the NCC over the input depth's by min_gain; smaller moves are free.
TEST(PhotometricRefinement, LargeMovesNeedTheirGain) {
  const research::PlaneScene scene = Scene();
  const cv::Mat off(scene.reference.image.size(), CV_32F, cv::Scalar(kPlaneDepth * 1.25));
  PhotometricRefinementOptions options = TwoRounds();
  options.min_gain = 1.5;  // more than the plane's NCC (about 0.9) minus all but strongly negative NCCs 25 % off it
  EXPECT_LT(RefinedShareOnPlane(scene, off, options, 0.005), 0.1);
  options.gain_free_range = 0.3;  // the 20 % move back onto the plane is now free
  EXPECT_GT(RefinedShareOnPlane(scene, off, options, 0.005), 0.9);
}

TEST(PhotometricRefinement, PixelsWithoutDepthStayWithout) {
  const research::PlaneScene scene = Scene();
  cv::Mat depth(scene.reference.image.size(), CV_32F, cv::Scalar(kPlaneDepth * 1.03));
  depth(cv::Rect(40, 30, 20, 20)).setTo(0);
  const PhotometricRefinementResult result =
      RefineDepthPhotometrically(Full(scene.reference), Sources(scene), depth, TwoRounds());
  EXPECT_EQ(cv::countNonZero(result.depth(cv::Rect(40, 30, 20, 20))), 0);
  EXPECT_GT(ShareOnPlane(result.depth, 0.005), 0.8);
}

TEST(PhotometricRefinement, ScalesTheViewsToAHalfSizeMap) {
  const research::PlaneScene scene = Scene();
  const cv::Mat depth(60, 80, CV_32F, cv::Scalar(kPlaneDepth * 0.96));
  PhotometricRefinementOptions options = TwoRounds();
  options.window_radius = 2;
  const PhotometricRefinementResult refined =
      RefineDepthMapPhotometrically(scene.reference, scene.sources, depth, options);
  ASSERT_EQ(refined.depth.size(), depth.size());
  EXPECT_GT(ShareOnPlane(refined.depth, 0.005), 0.8);
  options.rounds = 0;  // off: the map comes back as it was
  EXPECT_EQ(cv::norm(RefineDepthMapPhotometrically(scene.reference, scene.sources, depth, options).depth, depth,
                     cv::NORM_INF),
            0.0);
}

// A window follows the map's surface, so an isolated wrong pixel is judged by its neighbours' depths: its NCC
// peaks where it already is. Later rounds that follow the median bring it onto the plane.
TEST(PhotometricRefinement, LaterRoundsFollowingTheMedianMendIsolatedPixels) {
  const research::PlaneScene scene = Scene();
  cv::Mat depth(scene.reference.image.size(), CV_32F, cv::Scalar(kPlaneDepth));
  std::vector<cv::Point> isolated;
  for (int r = 12; r < depth.rows - 12; r += 6)
    for (int c = 12; c < depth.cols - 12; c += 6) {
      depth.at<float>(r, c) = static_cast<float>(kPlaneDepth * 1.012);
      isolated.emplace_back(c, r);
    }
  auto share_mended = [&](const cv::Mat& refined) {
    int mended = 0;
    for (const cv::Point& p : isolated) mended += std::abs(refined.at<float>(p) / kPlaneDepth - 1) <= 0.004;
    return static_cast<double>(mended) / isolated.size();
  };
  PhotometricRefinementOptions options = TwoRounds();
  options.first_shape_sigma = 0;  // the blurred first round would mend them too
  options.shape_median_size = 0;
  EXPECT_LT(share_mended(RefineDepthPhotometrically(Full(scene.reference), Sources(scene), depth, options).depth), 0.2);
  options.shape_median_size = 5;
  const PhotometricRefinementResult mended =
      RefineDepthPhotometrically(Full(scene.reference), Sources(scene), depth, options);
  EXPECT_GT(share_mended(mended.depth), 0.8);
  EXPECT_GT(ShareOnPlane(mended.depth, 0.005), 0.95);
}

// A window follows the input's shape. Where that shape is wrong at a fine scale (here a ripple of 3 % on a plane),
// it matches nowhere and the pixel keeps its part of the ripple; following the input blurred, the first round
// brings the ripple onto the plane.
TEST(PhotometricRefinement, FirstRoundFollowingTheBlurredInputFlattensAWrongFineShape) {
  const research::PlaneScene scene = Scene();
  cv::Mat depth(scene.reference.image.size(), CV_32F);
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c)
      depth.at<float>(r, c) = static_cast<float>(kPlaneDepth * (1 + 0.03 * std::sin(2 * M_PI * c / 6.0)));
  PhotometricRefinementOptions options = TwoRounds();
  options.rounds = 1;
  options.shape_median_size = 0;
  options.drop_unconfirmed = 0;
  options.first_shape_sigma = 0;
  const double rippled = ShareOnPlane(depth, 0.005);
  EXPECT_LT(RefinedShareOnPlane(scene, depth, options, 0.005), rippled + 0.2);
  options.first_shape_sigma = 12;
  EXPECT_GT(RefinedShareOnPlane(scene, depth, options, 0.005), 0.9);
}

// Following the median doubles the later rounds' hypotheses; with few first-round steps they outnumber the
// first round's, and the per-hypothesis scores must have room for them.
TEST(PhotometricRefinement, LaterRoundsMayTestMoreHypothesesThanTheFirst) {
  const research::PlaneScene scene = Scene();
  const cv::Mat off(scene.reference.image.size(), CV_32F, cv::Scalar(kPlaneDepth * 1.04));
  PhotometricRefinementOptions options = TwoRounds();
  options.steps_per_side = 2;  // 5 first-round hypotheses, 17 in the second
  options.refine_steps_per_side = 4;
  ASSERT_EQ(options.shape_median_size, 5);
  ASSERT_EQ(ShareOnPlane(off, 0.01), 0.0);
  // The coarse first round leaves part of the pixels off (about half come within 1 %).
  EXPECT_GT(RefinedShareOnPlane(scene, off, options, 0.01), 0.4);
}

TEST(PhotometricRefinement, DropsTheDepthsItFindsNoPeakForWhenAsked) {
  const research::PlaneScene scene = Scene();
  const cv::Mat far_off(scene.reference.image.size(), CV_32F, cv::Scalar(kPlaneDepth * 2.0));
  PhotometricRefinementOptions strict = TwoRounds();
  strict.min_ncc = 0.8;  // no peak: see KeepsDepthsItFindsNoPeakFor
  strict.drop_unconfirmed = 1;
  const PhotometricRefinementResult textured =
      RefineDepthPhotometrically(Full(scene.reference), Sources(scene), far_off, strict);
  EXPECT_GT(textured.dropped_fraction, 0.9);
  EXPECT_NEAR(1.0 - cv::countNonZero(textured.depth) / static_cast<double>(far_off.total()), textured.dropped_fraction,
              1e-9);

  research::PlaneScene flat = scene;
  flat.reference.image.setTo(cv::Scalar(128, 128, 128));
  for (InputView& source : flat.sources) source.image.setTo(cv::Scalar(128, 128, 128));
  const cv::Mat near(scene.reference.image.size(), CV_32F, cv::Scalar(kPlaneDepth * 1.03));
  const PhotometricRefinementResult kept =
      RefineDepthPhotometrically(Full(flat.reference), Sources(flat), near, strict);
  EXPECT_EQ(kept.dropped_fraction, 0.0);  // flat windows keep their depth under 1
  EXPECT_EQ(cv::norm(kept.depth, near, cv::NORM_INF), 0.0);
  strict.drop_unconfirmed = 2;
  const PhotometricRefinementResult dropped =
      RefineDepthPhotometrically(Full(flat.reference), Sources(flat), near, strict);
  EXPECT_EQ(dropped.dropped_fraction, 1.0);
  EXPECT_EQ(cv::countNonZero(dropped.depth), 0);
}

TEST(PhotometricRefinement, RejectsBadOptionsNamingThem) {
  PhotometricRefinementOptions options = TwoRounds();
  options.search_range = 0.7;
  PhotometricRefinementOptions median = TwoRounds();
  median.shape_median_size = 4;
  EXPECT_THROW(median.Check(), std::invalid_argument);
  PhotometricRefinementOptions drop = TwoRounds();
  drop.drop_unconfirmed = 3;
  EXPECT_THROW(drop.Check(), std::invalid_argument);
  PhotometricRefinementOptions blur = TwoRounds();
  blur.first_shape_sigma = -1;
  EXPECT_THROW(blur.Check(), std::invalid_argument);
  try {
    options.Check("--PhotometricRefinement.");
    FAIL() << "no error";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("--PhotometricRefinement.search_range"), std::string::npos)
        << error.what();
  }
  const research::PlaneScene scene = Scene();
  EXPECT_THROW(RefineDepthPhotometrically(Full(scene.reference), {}, cv::Mat(120, 160, CV_32F, 1.0f), TwoRounds()),
               std::invalid_argument);
  EXPECT_THROW(
      RefineDepthPhotometrically(Full(scene.reference), Sources(scene), cv::Mat(60, 80, CV_32F, 1.0f), TwoRounds()),
      std::invalid_argument);
}

}  // namespace
}  // namespace mvs
