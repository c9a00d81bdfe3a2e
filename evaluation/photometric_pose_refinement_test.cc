// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/photometric_pose_refinement.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>

namespace mvs {
namespace {

// A tilted textured plane z = 4 + 0.2 x seen by a reference at the origin and a source 0.4 to the side; both
// images are rendered exactly (ray-plane intersection), the source with another exposure.
constexpr int kWidth = 320, kHeight = 240;

Eigen::Matrix3d Intrinsics() {
  Eigen::Matrix3d K;
  K << 300, 0, 160, 0, 300, 120, 0, 0, 1;
  return K;
}

double Texture(double x, double y) {
  return 128 + 40 * std::sin(3.1 * x + 1.3 * y) + 30 * std::sin(-2.3 * x + 4.7 * y + 1) +
         25 * std::sin(7.9 * x - 5.1 * y + 2) + 15 * std::sin(11.0 * x + 13.0 * y);
}

// Renders the plane from (R, t); *depth (optional) gets the camera z.
cv::Mat Render(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double gain, double bias, cv::Mat* depth) {
  const Eigen::Matrix3d K_inv = Intrinsics().inverse();
  const Eigen::Vector3d centre = -R.transpose() * t;
  cv::Mat image(kHeight, kWidth, CV_32F);
  if (depth) *depth = cv::Mat(kHeight, kWidth, CV_32F);
  for (int r = 0; r < kHeight; ++r)
    for (int c = 0; c < kWidth; ++c) {
      const Eigen::Vector3d ray = R.transpose() * (K_inv * Eigen::Vector3d(c, r, 1.0));
      // centre + s ray on z - 0.2 x = 4.
      const double s = (4 - centre.z() + 0.2 * centre.x()) / (ray.z() - 0.2 * ray.x());
      const Eigen::Vector3d point = centre + s * ray;
      image.at<float>(r, c) = static_cast<float>(gain * Texture(point.x(), point.y()) + bias);
      if (depth) depth->at<float>(r, c) = static_cast<float>((R * point + t).z());
    }
  return image;
}

TEST(RefineSourcePose, RecoversAPerturbedSourcePoseAndTheExposure) {
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
  cv::Mat depth;
  const cv::Mat reference = Render(identity, Eigen::Vector3d::Zero(), 1.0, 0.0, &depth);
  const Eigen::Matrix3d R_true = Eigen::AngleAxisd(-3.0 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d centre_true(0.4, 0.05, 0.0);
  const Eigen::Vector3d t_true = -R_true * centre_true;
  const cv::Mat source = Render(R_true, t_true, 1.15, 8.0, nullptr);

  // The pose a registration error gives: 0.6 degrees about a slanted axis and 3 cm off (about 6 px here).
  const Eigen::Matrix3d R_off =
      Eigen::AngleAxisd(0.6 * M_PI / 180, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix() * R_true;
  const Eigen::Vector3d t_off = R_off * -(centre_true + Eigen::Vector3d(0.02, -0.02, 0.01));
  const PhotometricPoseRefinementResult result = RefineSourcePose(
      reference, depth, Intrinsics(), identity, Eigen::Vector3d::Zero(), source, Intrinsics(), R_off, t_off);
  const double rotation_error = Eigen::AngleAxisd(result.R * R_true.transpose()).angle() * 180 / M_PI;
  const double centre_error = (-result.R.transpose() * result.t - centre_true).norm();
  EXPECT_LT(rotation_error, 0.02);
  EXPECT_LT(centre_error, 0.003);
  EXPECT_NEAR(result.rotation_change_deg, 0.6, 0.05);
  EXPECT_NEAR(result.translation_change, std::sqrt(0.02 * 0.02 * 2 + 0.01 * 0.01), 0.004);
  EXPECT_GT(result.initial_residual, 5.0);
  EXPECT_LT(result.final_residual, 0.5);
  EXPECT_GT(result.num_pixels, 1000);

  // From the true pose it stays there.
  const PhotometricPoseRefinementResult stay = RefineSourcePose(
      reference, depth, Intrinsics(), identity, Eigen::Vector3d::Zero(), source, Intrinsics(), R_true, t_true);
  EXPECT_LT(stay.rotation_change_deg, 0.01);
  EXPECT_LT(stay.translation_change, 0.002);
}

TEST(RefineSourcePose, RejectsInputsThatDoNotFit) {
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
  cv::Mat depth;
  const cv::Mat image = Render(identity, Eigen::Vector3d::Zero(), 1.0, 0.0, &depth);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  cv::Mat colour;
  cv::merge(std::vector<cv::Mat>{image, image, image}, colour);
  EXPECT_THROW(RefineSourcePose(colour, depth, Intrinsics(), identity, zero, image, Intrinsics(), identity, zero),
               std::invalid_argument);
  EXPECT_THROW(RefineSourcePose(image, depth(cv::Rect(0, 0, 10, 10)).clone(), Intrinsics(), identity, zero, image,
                                Intrinsics(), identity, zero),
               std::invalid_argument);
  // A source looking the other way sees none of the plane.
  const Eigen::Matrix3d away = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_THROW(RefineSourcePose(image, depth, Intrinsics(), identity, zero, image, Intrinsics(), away, zero),
               std::invalid_argument);
  PhotometricPoseRefinementOptions options;
  options.blur_sigmas = {};
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace mvs
