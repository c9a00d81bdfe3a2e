// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/photometric_augmentation.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace mvs {

void PhotometricAugmentationOptions::Check() const {
  auto fail = [](const std::string& message) {
    throw std::invalid_argument("PhotometricAugmentationOptions: " + message);
  };
  auto probability_ok = [](double p) { return p >= 0 && p <= 1; };
  if (!probability_ok(probability) || !probability_ok(blur_probability) || !probability_ok(motion_blur_probability) ||
      !probability_ok(jpeg_probability))
    fail("probabilities must be in [0, 1]");
  if (max_exposure_change < 0) fail("max_exposure_change must be >= 0");
  if (max_white_balance_change < 0 || max_white_balance_change >= 1) fail("max_white_balance_change must be in [0, 1)");
  if (max_gamma_change < 0 || max_gamma_change >= 1) fail("max_gamma_change must be in [0, 1)");
  if (max_vignetting < 0 || max_vignetting >= 1) fail("max_vignetting must be in [0, 1)");
  if (max_blur_sigma < 0 || max_noise_sigma < 0) fail("max_blur_sigma and max_noise_sigma must be >= 0");
  if (max_motion_blur_length < 1) fail("max_motion_blur_length must be >= 1");
  if (min_jpeg_quality < 1 || min_jpeg_quality > 100) fail("min_jpeg_quality must be in [1, 100]");
}

cv::Mat AugmentPhotometrically(const cv::Mat& image, const PhotometricAugmentationOptions& options, Random* random) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 1))
    throw std::invalid_argument("AugmentPhotometrically: expected an 8-bit BGR or gray image");
  if (!random->Bernoulli(options.probability)) return image.clone();
  // Every draw happens whatever is enabled, so that one option does not shift the others' draws.
  const double exposure = std::exp(random->Uniform(-1.0, 1.0) * std::log1p(options.max_exposure_change));
  double channel_gain[3];
  for (double& gain : channel_gain) gain = 1.0 + random->Uniform(-1.0, 1.0) * options.max_white_balance_change;
  const double gamma = 1.0 + random->Uniform(-1.0, 1.0) * options.max_gamma_change;
  const double vignetting = random->Uniform(0.0, options.max_vignetting);
  const double centre_x = random->Uniform(0.4, 0.6), centre_y = random->Uniform(0.4, 0.6);
  const bool blur = random->Bernoulli(options.blur_probability);
  const double blur_sigma = random->Uniform(0.3, std::max(0.3, options.max_blur_sigma));
  const bool motion_blur = random->Bernoulli(options.motion_blur_probability);
  const int motion_length = random->UniformInt(2, std::max(2, options.max_motion_blur_length));
  const double motion_angle = random->Uniform(0.0, M_PI);
  const double noise_sigma = random->Uniform(0.0, options.max_noise_sigma);
  const bool jpeg = random->Bernoulli(options.jpeg_probability);
  const int jpeg_quality = random->UniformInt(options.min_jpeg_quality, 95);

  cv::Mat work;
  image.convertTo(work, CV_32F, 1.0 / 255);
  if (blur && options.max_blur_sigma > 0) cv::GaussianBlur(work, work, cv::Size(), blur_sigma);
  if (motion_blur) {
    const int size = 2 * motion_length + 1;
    cv::Mat kernel(size, size, CV_32F, cv::Scalar(0));
    const cv::Point2d centre(motion_length, motion_length), direction(std::cos(motion_angle), std::sin(motion_angle));
    cv::line(kernel, centre - direction * motion_length, centre + direction * motion_length, cv::Scalar(1.0), 1,
             cv::LINE_AA);
    kernel /= cv::sum(kernel)[0];
    cv::filter2D(work, work, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  }
  const int channels = work.channels();
  const double diagonal = std::hypot(0.5, 0.5);
  for (int r = 0; r < work.rows; ++r) {
    float* row = work.ptr<float>(r);
    const double dy = static_cast<double>(r) / work.rows - centre_y;
    for (int c = 0; c < work.cols; ++c) {
      const double dx = static_cast<double>(c) / work.cols - centre_x;
      const double radius = std::min(1.0, std::hypot(dx, dy) / diagonal);
      const double fall_off = 1.0 - vignetting * radius * radius;
      for (int k = 0; k < channels; ++k) {
        const double gain = exposure * fall_off * (channels == 3 ? channel_gain[k] : 1.0);
        const double value = std::clamp(row[c * channels + k] * gain, 0.0, 1.0);
        const double toned = std::pow(value, gamma);
        const double noisy = toned + random->Normal(0.0, noise_sigma / 255.0) * std::sqrt(std::max(toned, 0.02));
        row[c * channels + k] = static_cast<float>(std::clamp(noisy, 0.0, 1.0));
      }
    }
  }
  cv::Mat out;
  work.convertTo(out, CV_8U, 255.0);
  if (jpeg) {
    std::vector<uchar> bytes;
    cv::imencode(".jpg", out, bytes, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
    out = cv::imdecode(bytes, channels == 3 ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
  }
  return out;
}

}  // namespace mvs
