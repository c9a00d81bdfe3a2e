// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/normals.h"

#include "colmap_plugin/formats/camera.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace mvs {

void NormalMapOptions::Check() const {
  if (window_radius < 1 || window_radius > 10)
    throw std::runtime_error("normal map: window_radius must lie in [1, 10]");
  if (window_step < 1) throw std::runtime_error("normal map: window_step must be >= 1");
  if (!(max_relative_depth_difference > 0.0)) {
    throw std::runtime_error("normal map: max_relative_depth_difference must be > 0");
  }
}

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
  const int radius = options.window_radius;
  const int step = std::min(options.window_step, radius);
  const int reach = radius / step * step;  // the sampled offsets are multiples of step, so the centre is one
  // Rows are independent; OpenCV's threads (TBB) also nest inside the geometric filter's per-view workers.
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      for (int c = 0; c < width; ++c) {
        const double d = depth.at(r, c);
        if (!(d > 0.0)) continue;
        const Eigen::Vector3d& center = points[static_cast<size_t>(r) * width + c];
        const double max_difference = options.max_relative_depth_difference * d;
        // Moments of the usable window points (relative to the centre, for precision) and of their pixel offsets.
        // The outer products' six distinct entries only, and the offsets' moments in integers (exact): the same
        // sums, in the same order, as Eigen's full 3x3 accumulation, so the same normals bit for bit.
        double sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
        long su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
        int count = 0;
        for (int dr = -reach; dr <= reach; dr += step) {
          const int rr = r + dr;
          if (rr < 0 || rr >= height) continue;
          for (int dc = -reach; dc <= reach; dc += step) {
            const int cc = c + dc;
            if (cc < 0 || cc >= width) continue;
            const double dn = depth.at(rr, cc);
            if (!(dn > 0.0) || std::abs(dn - d) > max_difference) continue;
            const Eigen::Vector3d& q = points[static_cast<size_t>(rr) * width + cc];
            const double px = q.x() - center.x(), py = q.y() - center.y(), pz = q.z() - center.z();
            sx += px, sy += py, sz += pz;
            xx += px * px, xy += px * py, xz += px * pz, yy += py * py, yz += py * pz, zz += pz * pz;
            su += dc, sv += dr, suu += dc * dc, svv += dr * dr, suv += dc * dr;
            ++count;
          }
        }
        if (count < 3) continue;
        // The usable pixels must not lie on one image line (then the plane through them is undetermined).
        const double mean_u = static_cast<double>(su) / count, mean_v = static_cast<double>(sv) / count;
        const double cuu = static_cast<double>(suu) / count - mean_u * mean_u;
        const double cvv = static_cast<double>(svv) / count - mean_v * mean_v;
        const double cuv = static_cast<double>(suv) / count - mean_u * mean_v;
        if (cuu * cvv - cuv * cuv < 1e-6) continue;
        const Eigen::Vector3d sum(sx, sy, sz);
        Eigen::Matrix3d sum_outer;
        sum_outer << xx, xy, xz, xy, yy, yz, xz, yz, zz;
        const Eigen::Vector3d mean = sum / count;
        const Eigen::Matrix3d covariance = sum_outer / count - mean * mean.transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
        solver.computeDirect(covariance);
        Eigen::Vector3d n = solver.eigenvectors().col(0);  // smallest eigenvalue: the plane normal
        const double norm = n.norm();
        if (!(norm > 0.0) || !n.allFinite()) continue;
        n /= norm;
        if (n.dot(center) > 0.0) n = -n;  // face the camera: the ray to the point is `center`
        for (int k = 0; k < 3; ++k) normals.at(r, c, k) = static_cast<float>(n[k]);
      }
    }
  });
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

int WriteMissingNormalMaps(const Workspace& workspace, const std::string& type, const NormalMapOptions& options) {
  int written = 0;
  for (const View& view : workspace.views()) {
    const std::string depth_path = workspace.DepthMapPath(view.name, type);
    const std::string normal_path = workspace.NormalMapPath(view.name, type);
    if (!std::filesystem::exists(depth_path) || std::filesystem::exists(normal_path)) continue;
    const MatFile depth = ReadMatFile(depth_path, 1);
    const PinholeCamera camera = view.ScaledTo(depth.width(), depth.height());
    WriteMatFile(normal_path, ComputeNormalMap(depth, camera.K, options));
    ++written;
  }
  return written;
}

}  // namespace mvs
