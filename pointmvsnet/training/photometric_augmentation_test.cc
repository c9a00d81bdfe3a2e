// SPDX-License-Identifier: BSD-3-Clause
// Per-view photometric augmentation: deterministic per seed, different per view, geometry untouched, each effect
// doing what it says.
#include "pointmvsnet/training/photometric_augmentation.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace mvs {
namespace {

cv::Mat Texture() {
  cv::Mat image(96, 128, CV_8UC3);
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c)
      image.at<cv::Vec3b>(r, c) =
          cv::Vec3b((c * 7 + r * 3) % 200 + 20, (c * c + r) % 180 + 40, ((r / 8 + c / 8) % 2) * 150 + 50);
  return image;
}

PhotometricAugmentationOptions Nothing() {
  PhotometricAugmentationOptions options;
  options.max_exposure_change = 0;
  options.max_white_balance_change = 0;
  options.max_gamma_change = 0;
  options.max_vignetting = 0;
  options.blur_probability = 0;
  options.motion_blur_probability = 0;
  options.max_noise_sigma = 0;
  options.jpeg_probability = 0;
  options.probability = 1;
  return options;
}

double MeanAbsDifference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  return cv::mean(diff.reshape(1))[0];
}

TEST(PhotometricAugmentation, SameSeedSameImageOtherSeedOtherImage) {
  const cv::Mat image = Texture();
  const PhotometricAugmentationOptions options;
  Random a(3), b(3), c(4);
  const cv::Mat first = AugmentPhotometrically(image, options, &a);
  EXPECT_EQ(MeanAbsDifference(first, AugmentPhotometrically(image, options, &b)), 0.0);
  EXPECT_GT(MeanAbsDifference(first, AugmentPhotometrically(image, options, &c)), 0.5);
  EXPECT_EQ(first.size(), image.size());
  EXPECT_EQ(first.type(), image.type());
}

TEST(PhotometricAugmentation, WithEveryEffectOffTheImageIsUnchanged) {
  const cv::Mat image = Texture();
  Random random(1);
  EXPECT_LE(MeanAbsDifference(image, AugmentPhotometrically(image, Nothing(), &random)), 0.01);
  PhotometricAugmentationOptions never;
  never.probability = 0;
  EXPECT_EQ(MeanAbsDifference(image, AugmentPhotometrically(image, never, &random)), 0.0);
}

TEST(PhotometricAugmentation, EachEffectChangesWhatItShould) {
  const cv::Mat flat(64, 64, CV_8UC3, cv::Scalar::all(128));
  // Exposure: a uniform gain (a flat image stays flat, its level moves).
  PhotometricAugmentationOptions exposure = Nothing();
  exposure.max_exposure_change = 0.5;
  double largest_change = 0;
  for (uint64_t seed = 0; seed < 8; ++seed) {
    Random random(seed);
    const cv::Mat out = AugmentPhotometrically(flat, exposure, &random);
    cv::Scalar mean, stddev;
    cv::meanStdDev(out.reshape(1), mean, stddev);
    EXPECT_LT(stddev[0], 1.0);
    largest_change = std::max(largest_change, std::abs(mean[0] - 128));
  }
  EXPECT_GT(largest_change, 10);
  // Vignetting: the corners darker than the centre.
  PhotometricAugmentationOptions vignetting = Nothing();
  vignetting.max_vignetting = 0.9;
  Random random(2);
  const cv::Mat vignetted = AugmentPhotometrically(flat, vignetting, &random);
  EXPECT_LT(vignetted.at<cv::Vec3b>(0, 0)[0] + 5, vignetted.at<cv::Vec3b>(32, 32)[0]);
  // White balance: channels move apart on a grey image.
  PhotometricAugmentationOptions balance = Nothing();
  balance.max_white_balance_change = 0.3;
  const cv::Mat balanced = AugmentPhotometrically(flat, balance, &random);
  const cv::Vec3b pixel = balanced.at<cv::Vec3b>(10, 10);
  EXPECT_GT(std::max({std::abs(pixel[0] - pixel[1]), std::abs(pixel[1] - pixel[2]), std::abs(pixel[0] - pixel[2])}), 2);
  // Noise: a flat image gets texture.
  PhotometricAugmentationOptions noise = Nothing();
  noise.max_noise_sigma = 20;
  double noisiest = 0;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    Random r(seed);
    cv::Scalar mean, stddev;
    cv::meanStdDev(AugmentPhotometrically(flat, noise, &r).reshape(1), mean, stddev);
    noisiest = std::max(noisiest, stddev[0]);
  }
  EXPECT_GT(noisiest, 3);
  // Blur: less high-frequency energy on a texture.
  PhotometricAugmentationOptions blur = Nothing();
  blur.blur_probability = 1;
  blur.max_blur_sigma = 2;
  const cv::Mat image = Texture();
  const cv::Mat blurred = AugmentPhotometrically(image, blur, &random);
  cv::Mat lap_before, lap_after;
  cv::Laplacian(image, lap_before, CV_32F);
  cv::Laplacian(blurred, lap_after, CV_32F);
  EXPECT_LT(cv::norm(lap_after), 0.8 * cv::norm(lap_before));
}

TEST(PhotometricAugmentation, ChecksItsOptionsAndInput) {
  PhotometricAugmentationOptions bad;
  bad.probability = 1.5;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  bad = PhotometricAugmentationOptions();
  bad.min_jpeg_quality = 0;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  EXPECT_NO_THROW(PhotometricAugmentationOptions().Check());
  Random random(0);
  EXPECT_THROW(AugmentPhotometrically(cv::Mat(4, 4, CV_32FC3), PhotometricAugmentationOptions(), &random),
               std::invalid_argument);
}

}  // namespace
}  // namespace mvs
