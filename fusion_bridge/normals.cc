#include "fusion_bridge/normals.h"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

namespace mvs {

void NormalMapOptions::Check() const {
  if (!(max_relative_depth_difference > 0.0)) {
    throw std::runtime_error("normal map: max_relative_depth_difference must be > 0");
  }
}

namespace {

// Tangent along one image axis from the neighbours at -1 and +1; false when neither side is usable.
bool Tangent(const Eigen::Vector3d& center, double depth, const Eigen::Vector3d* minus, double minus_depth,
             const Eigen::Vector3d* plus, double plus_depth, double max_relative, Eigen::Vector3d* tangent) {
  const auto usable = [&](const Eigen::Vector3d* p, double d) {
    return p != nullptr && d > 0.0 && std::abs(d - depth) <= max_relative * depth;
  };
  const bool use_minus = usable(minus, minus_depth);
  const bool use_plus = usable(plus, plus_depth);
  if (use_minus && use_plus) {
    *tangent = *plus - *minus;
  } else if (use_plus) {
    *tangent = *plus - center;
  } else if (use_minus) {
    *tangent = center - *minus;
  } else {
    return false;
  }
  return true;
}

}  // namespace

MatFile ComputeNormalMap(const MatFile& depth, const Eigen::Matrix3d& K, const NormalMapOptions& options) {
  options.Check();
  if (depth.channels() != 1 || depth.empty()) {
    throw std::runtime_error("ComputeNormalMap: expected a non-empty 1-channel depth map, got " +
                             std::to_string(depth.width()) + "x" + std::to_string(depth.height()) + "x" +
                             std::to_string(depth.channels()));
  }
  const int width = depth.width();
  const int height = depth.height();
  const Eigen::Matrix3d K_inv = K.inverse();
  // Back-projected points of the whole map, so each is computed once.
  std::vector<Eigen::Vector3d> points(static_cast<size_t>(width) * height);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      points[static_cast<size_t>(r) * width + c] = depth.at(r, c) * (K_inv * Eigen::Vector3d(c, r, 1.0));
    }
  }
  MatFile normals(width, height, 3, 0.0f);
  const double max_relative = options.max_relative_depth_difference;
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      const double d = depth.at(r, c);
      if (!(d > 0.0)) continue;
      const Eigen::Vector3d& center = points[static_cast<size_t>(r) * width + c];
      const auto point = [&](int rr, int cc) -> const Eigen::Vector3d* {
        if (rr < 0 || rr >= height || cc < 0 || cc >= width) return nullptr;
        return &points[static_cast<size_t>(rr) * width + cc];
      };
      const auto depth_at = [&](int rr, int cc) {
        return (rr < 0 || rr >= height || cc < 0 || cc >= width) ? 0.0 : static_cast<double>(depth.at(rr, cc));
      };
      Eigen::Vector3d du, dv;
      if (!Tangent(center, d, point(r, c - 1), depth_at(r, c - 1), point(r, c + 1), depth_at(r, c + 1),
                   max_relative, &du) ||
          !Tangent(center, d, point(r - 1, c), depth_at(r - 1, c), point(r + 1, c), depth_at(r + 1, c),
                   max_relative, &dv)) {
        continue;
      }
      Eigen::Vector3d n = du.cross(dv);
      const double norm = n.norm();
      if (!(norm > 0.0) || !std::isfinite(norm)) continue;
      n /= norm;
      if (n.dot(center) > 0.0) n = -n;  // face the camera: the ray to the point is `center`
      for (int k = 0; k < 3; ++k) normals.at(r, c, k) = static_cast<float>(n[k]);
    }
  }
  return normals;
}

void MaskNormalMap(const MatFile& depth, MatFile* normals) {
  if (normals->width() != depth.width() || normals->height() != depth.height() || normals->channels() != 3) {
    throw std::runtime_error("MaskNormalMap: normal map " + std::to_string(normals->width()) + "x" +
                             std::to_string(normals->height()) + "x" + std::to_string(normals->channels()) +
                             " does not match the depth map " + std::to_string(depth.width()) + "x" +
                             std::to_string(depth.height()));
  }
  for (int r = 0; r < depth.height(); ++r) {
    for (int c = 0; c < depth.width(); ++c) {
      if (depth.at(r, c) > 0.0f) continue;
      for (int k = 0; k < 3; ++k) normals->at(r, c, k) = 0.0f;
    }
  }
}

}  // namespace mvs
