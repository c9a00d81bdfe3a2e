// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/sparse_gt_check.h"

#include "colmap_plugin/formats/mat_file.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace mvs {

namespace {

// GT depth at image coordinate (u, v): 1/z interpolated bilinearly (exact on planes, since 1/z is affine
// in image coordinates there); false at borders, background and depth edges.
bool DepthAt(const MatFile& depth, double u, double v, double* out) {
  const int c0 = static_cast<int>(std::floor(u)), r0 = static_cast<int>(std::floor(v));
  if (c0 < 0 || r0 < 0 || c0 + 1 >= depth.width() || r0 + 1 >= depth.height()) return false;
  const double d[4] = {depth.at(r0, c0), depth.at(r0, c0 + 1), depth.at(r0 + 1, c0), depth.at(r0 + 1, c0 + 1)};
  const double lo = std::min({d[0], d[1], d[2], d[3]}), hi = std::max({d[0], d[1], d[2], d[3]});
  if (lo <= 0 || hi > 1.02 * lo) return false;
  const double a = u - c0, b = v - r0;
  *out = 1.0 / ((1 - b) * ((1 - a) / d[0] + a / d[1]) + b * ((1 - a) / d[2] + a / d[3]));
  return true;
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<size_t>(q * values.size()))];
}

}  // namespace

SparseGroundTruthReport CompareSparseWithGroundTruth(const SparseModel& model, const std::string& gt_depth_dir) {
  std::map<uint32_t, MatFile> depths;
  for (const auto& [id, image] : model.images) depths[id] = ReadMatFile(gt_depth_dir + "/" + image.name + ".bin", 1);
  SparseGroundTruthReport report;
  report.num_points = model.points3D.size();
  std::vector<double> errors, reprojection;
  for (const auto& [point_id, point] : model.points3D) {
    for (const auto& element : point.track) {
      const Image& image = model.images.at(element.image_id);
      const Eigen::Vector3d x = image.R() * point.xyz + image.tvec;
      const Eigen::Vector2d projected = (model.cameras.at(image.camera_id).K() * x).hnormalized();
      reprojection.push_back((image.points2D.at(element.point2D_idx) - projected).norm());
      double gt = 0;
      if (!DepthAt(depths.at(element.image_id), projected.x(), projected.y(), &gt)) continue;
      errors.push_back(std::abs(x.z() - gt) / gt);
    }
  }
  if (errors.empty()) throw std::runtime_error("CompareSparseWithGroundTruth: no sparse point lands on ground truth");
  report.num_compared = errors.size();
  report.median_relative_depth_error = Percentile(errors, 0.5);
  report.p90_relative_depth_error = Percentile(errors, 0.9);
  report.median_reprojection_error = Percentile(reprojection, 0.5);
  for (const double offset : report.transfer_offsets) {
    std::vector<double> transfer;
    for (const auto& [point_id, point] : model.points3D) {
      for (size_t i = 0; i < point.track.size(); ++i) {
        const Image& a = model.images.at(point.track[i].image_id);
        const Eigen::Vector2d xa = a.points2D.at(point.track[i].point2D_idx) + Eigen::Vector2d::Constant(offset);
        double depth = 0;
        if (!DepthAt(depths.at(a.image_id), xa.x(), xa.y(), &depth)) continue;
        const Eigen::Vector3d ray = model.cameras.at(a.camera_id).K().inverse() * xa.homogeneous();
        const Eigen::Vector3d world = a.R().transpose() * (depth * ray - a.tvec);
        for (size_t j = 0; j < point.track.size(); ++j) {
          if (j == i) continue;
          const Image& b = model.images.at(point.track[j].image_id);
          const Eigen::Vector2d xb = b.points2D.at(point.track[j].point2D_idx) + Eigen::Vector2d::Constant(offset);
          const Eigen::Vector3d p = model.cameras.at(b.camera_id).K() * (b.R() * world + b.tvec);
          transfer.push_back((p.hnormalized() - xb).norm());
        }
      }
    }
    report.median_transfer_errors.push_back(Percentile(transfer, 0.5));
  }
  return report;
}

}  // namespace mvs
