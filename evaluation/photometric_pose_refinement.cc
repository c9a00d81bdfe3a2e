// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/photometric_pose_refinement.h"

#include "evaluation/statistics.h"

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>
#include <ceres/rotation.h>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace mvs {
namespace {

using Image = ceres::Grid2D<float, 1>;
using Interpolator = ceres::BiCubicInterpolator<Image>;

// One reference pixel: its surface point in the initial source frame and its (blurred) reference intensity.
// The correction acts on the source frame: x = exp(rotation) x0 + translation.
struct PhotometricResidual {
  PhotometricResidual(const Interpolator* source, const Eigen::Matrix3d& K, const Eigen::Vector3d& point,
                      double reference_intensity)
      : source_(source), K_(K), point_(point), reference_(reference_intensity) {}

  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* brightness, T* residual) const {
    const T initial[3] = {T(point_.x()), T(point_.y()), T(point_.z())};
    T x[3];
    ceres::AngleAxisRotatePoint(rotation, initial, x);
    for (int i = 0; i < 3; ++i) x[i] += translation[i];
    if (!(x[2] > T(1e-9))) return false;
    const T u = (T(K_(0, 0)) * x[0] + T(K_(0, 1)) * x[1]) / x[2] + T(K_(0, 2));
    const T v = T(K_(1, 1)) * x[1] / x[2] + T(K_(1, 2));
    T intensity;
    source_->Evaluate(v, u, &intensity);
    residual[0] = ceres::exp(brightness[0]) * intensity + brightness[1] - T(reference_);
    return true;
  }

  const Interpolator* source_;
  Eigen::Matrix3d K_;
  Eigen::Vector3d point_;
  double reference_;
};

cv::Mat ToFloatGray(const cv::Mat& image, const char* what) {
  if (image.empty() || image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_32F))
    throw std::invalid_argument(std::string("RefineSourcePose: the ") + what +
                                " image must be one-channel CV_8U or CV_32F");
  cv::Mat out;
  image.convertTo(out, CV_32F);
  return out;
}

cv::Mat Blurred(const cv::Mat& image, double sigma) {
  cv::Mat out;
  cv::GaussianBlur(image, out, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
  return out;
}

Eigen::Matrix3d RotationFromAngleAxis(const double* angle_axis) {
  const Eigen::Vector3d omega(angle_axis[0], angle_axis[1], angle_axis[2]);
  if (omega.norm() == 0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
}

}  // namespace

void PhotometricPoseRefinementOptions::Check() const {
  if (blur_sigmas.empty()) throw std::invalid_argument("PhotometricPoseRefinementOptions: blur_sigmas is empty");
  for (double sigma : blur_sigmas)
    if (!(sigma > 0)) throw std::invalid_argument("PhotometricPoseRefinementOptions: blur sigmas must be > 0");
  if (!(textured_fraction > 0 && textured_fraction <= 1) || pixel_stride < 1 || border < 2 || !(huber_delta > 0) ||
      max_iterations < 1)
    throw std::invalid_argument(
        "PhotometricPoseRefinementOptions: textured_fraction in (0, 1], pixel_stride >= 1, "
        "border >= 2, huber_delta > 0 and max_iterations >= 1 are required");
}

PhotometricPoseRefinementResult RefineSourcePose(const cv::Mat& reference_gray, const cv::Mat& reference_depth,
                                                 const Eigen::Matrix3d& reference_K, const Eigen::Matrix3d& reference_R,
                                                 const Eigen::Vector3d& reference_t, const cv::Mat& source_gray,
                                                 const Eigen::Matrix3d& source_K, const Eigen::Matrix3d& source_R,
                                                 const Eigen::Vector3d& source_t,
                                                 const PhotometricPoseRefinementOptions& options) {
  options.Check();
  const cv::Mat reference = ToFloatGray(reference_gray, "reference");
  const cv::Mat source = ToFloatGray(source_gray, "source");
  if (reference_depth.type() != CV_32FC1 || reference_depth.size() != reference.size())
    throw std::invalid_argument("RefineSourcePose: the reference depth must be CV_32F at the reference image size");

  // Surface points of the reference in the initial source frame.
  const Eigen::Matrix3d R_rel = source_R * reference_R.transpose();
  const Eigen::Vector3d t_rel = source_t - R_rel * reference_t;
  const Eigen::Matrix3d K_inv = reference_K.inverse();
  double rotation[3] = {0, 0, 0}, translation[3] = {0, 0, 0}, brightness[2] = {0, 0};

  // One robust solve on images blurred by `sigma`; the pose stays fixed when `fix_pose` (brightness only).
  // Returns the median absolute residual after it and sets *count.
  auto solve_level = [&](double sigma, bool fix_pose, int* count) {
    const cv::Mat ref = Blurred(reference, sigma), src = Blurred(source, sigma);
    cv::Mat gx, gy, gradient;
    cv::Sobel(ref, gx, CV_32F, 1, 0, 3, 1.0 / 8);
    cv::Sobel(ref, gy, CV_32F, 0, 1, 3, 1.0 / 8);
    cv::magnitude(gx, gy, gradient);
    std::vector<float> candidates;
    for (int r = 0; r < ref.rows; r += options.pixel_stride)
      for (int c = 0; c < ref.cols; c += options.pixel_stride)
        if (reference_depth.at<float>(r, c) > 0) candidates.push_back(gradient.at<float>(r, c));
    if (candidates.empty()) throw std::invalid_argument("RefineSourcePose: the reference has no depth");
    const size_t cut =
        std::min(candidates.size() - 1, static_cast<size_t>((1.0 - options.textured_fraction) * candidates.size()));
    std::nth_element(candidates.begin(), candidates.begin() + cut, candidates.end());
    const float min_gradient = candidates[cut];

    const Image grid(src.ptr<float>(), 0, src.rows, 0, src.cols);
    const Interpolator interpolator(grid);
    const Eigen::Matrix3d R_now = RotationFromAngleAxis(rotation);
    ceres::Problem problem;
    *count = 0;
    for (int r = 0; r < ref.rows; r += options.pixel_stride)
      for (int c = 0; c < ref.cols; c += options.pixel_stride) {
        const float depth = reference_depth.at<float>(r, c);
        if (!(depth > 0) || gradient.at<float>(r, c) < min_gradient) continue;
        const Eigen::Vector3d point = R_rel * (depth * (K_inv * Eigen::Vector3d(c, r, 1.0))) + t_rel;
        // Kept only where it projects well inside the source at the current estimate.
        const Eigen::Vector3d now = R_now * point + Eigen::Vector3d(translation);
        if (!(now.z() > 0)) continue;
        const Eigen::Vector3d projected = source_K * now;
        const double u = projected.x() / projected.z(), v = projected.y() / projected.z();
        if (u < options.border || v < options.border || u > src.cols - 1 - options.border ||
            v > src.rows - 1 - options.border)
          continue;
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PhotometricResidual, 1, 3, 3, 2>(
                                     new PhotometricResidual(&interpolator, source_K, point, ref.at<float>(r, c))),
                                 new ceres::HuberLoss(options.huber_delta), rotation, translation, brightness);
        ++*count;
      }
    if (*count < 100)
      throw std::invalid_argument("RefineSourcePose: only " + std::to_string(*count) +
                                  " textured reference pixels with depth project into the source");
    if (fix_pose) {
      problem.SetParameterBlockConstant(rotation);
      problem.SetParameterBlockConstant(translation);
    }
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.max_num_iterations = options.max_iterations;
    solver.num_threads = 1;
    solver.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    ceres::Problem::EvaluateOptions evaluate;
    evaluate.apply_loss_function = false;
    std::vector<double> residuals;
    problem.Evaluate(evaluate, nullptr, &residuals, nullptr, nullptr);
    for (double& value : residuals) value = std::abs(value);
    return Median(std::move(residuals));
  };

  PhotometricPoseRefinementResult result;
  const double finest = options.blur_sigmas.back();
  result.initial_residual = solve_level(finest, /*fix_pose=*/true, &result.num_pixels);
  for (double sigma : options.blur_sigmas) result.final_residual = solve_level(sigma, false, &result.num_pixels);

  // x = C (R_s X + t_s) + dt  =>  R = C R_s, t = C t_s + dt.
  const Eigen::Matrix3d correction = RotationFromAngleAxis(rotation);
  result.R = correction * source_R;
  result.t = correction * source_t + Eigen::Vector3d(translation);
  result.rotation_change_deg = Eigen::Vector3d(rotation[0], rotation[1], rotation[2]).norm() * 180.0 / M_PI;
  result.translation_change = ((-result.R.transpose() * result.t) - (-source_R.transpose() * source_t)).norm();
  return result;
}

}  // namespace mvs
