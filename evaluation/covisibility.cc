// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/covisibility.h"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>

namespace mvs {
namespace {

void CheckDepthMap(const cv::Mat& depth, const char* what) {
  if (depth.empty() || depth.type() != CV_32FC1)
    throw std::invalid_argument(std::string("SeenBySources: the ") + what + " depth map is empty or not CV_32F");
}

bool SeenBy(const Eigen::Vector3d& point, const DepthView& source, double tolerance) {
  const Eigen::Vector3d in_source = source.R * point + source.t;
  if (!(in_source.z() > 0)) return false;
  const Eigen::Vector3d projected = source.K * in_source;
  const double u = projected.x() / projected.z(), v = projected.y() / projected.z();
  if (!std::isfinite(u) || !std::isfinite(v)) return false;
  // The four pixels around the projection: nearest-pixel lookup alone calls grazing surfaces occluded.
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  for (int dv = 0; dv <= 1; ++dv)
    for (int du = 0; du <= 1; ++du) {
      const int x = u0 + du, y = v0 + dv;
      if (x < 0 || y < 0 || x >= source.depth.cols || y >= source.depth.rows) continue;
      const float seen = source.depth.at<float>(y, x);
      if (seen > 0 && std::abs(seen - in_source.z()) <= tolerance * in_source.z()) return true;
    }
  return false;
}

}  // namespace

cv::Mat SeenBySources(const DepthView& reference, const std::vector<DepthView>& sources, double relative_tolerance) {
  CheckDepthMap(reference.depth, "reference");
  for (const DepthView& source : sources) CheckDepthMap(source.depth, "source");
  const Eigen::Matrix3d K_inv = reference.K.inverse();
  const Eigen::Matrix3d R_transpose = reference.R.transpose();
  cv::Mat mask(reference.depth.size(), CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < reference.depth.rows; ++r)
    for (int c = 0; c < reference.depth.cols; ++c) {
      const float depth = reference.depth.at<float>(r, c);
      if (!(depth > 0)) continue;
      const Eigen::Vector3d point = R_transpose * (depth * (K_inv * Eigen::Vector3d(c, r, 1.0)) - reference.t);
      for (const DepthView& source : sources)
        if (SeenBy(point, source, relative_tolerance)) {
          mask.at<uint8_t>(r, c) = 1;
          break;
        }
    }
  return mask;
}

cv::Mat MaskedDepth(const cv::Mat& depth, const cv::Mat& mask) {
  if (depth.size() != mask.size() || mask.type() != CV_8UC1)
    throw std::invalid_argument("MaskedDepth: the mask must be CV_8U and of the depth map's size");
  cv::Mat masked(depth.size(), depth.type(), cv::Scalar(0));
  depth.copyTo(masked, mask);
  return masked;
}

}  // namespace mvs
