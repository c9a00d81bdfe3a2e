// Developer tool (not installed): compares the sparse points of a COLMAP workspace (made from a rendered
// scene, e.g. by scripts/sparse_from_known_poses.sh) with the ground-truth depth maps.
// For each track element: camera z of the point vs the GT depth at its projection (bilinear over the
// integer-coordinate depth samples, skipped at depth edges). Prints count and relative-error percentiles.
// Usage: synthetic_sparse_gt_check WORKSPACE GT_DEPTH_DIR
#include "colmap_plugin/mat_file.h"
#include "colmap_plugin/sparse_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s WORKSPACE GT_DEPTH_DIR\n", argv[0]);
    return 1;
  }
  try {
    const mvs::SparseModel model = mvs::ReadSparseModel(std::string(argv[1]) + "/sparse");
    std::map<uint32_t, mvs::MatFile> depths;
    for (const auto& [id, image] : model.images) depths[id] = mvs::ReadMatFile(std::string(argv[2]) + "/" + image.name + ".bin", 1);
    std::vector<double> errors, reprojection;
    int skipped = 0;
    for (const auto& [point_id, point] : model.points3D) {
      for (const auto& element : point.track) {
        const mvs::Image& image = model.images.at(element.image_id);
        const mvs::Camera& camera = model.cameras.at(image.camera_id);
        const Eigen::Vector3d x = image.R() * point.xyz + image.tvec;
        const Eigen::Vector3d p = camera.K() * x;
        const double u = p.x() / p.z(), v = p.y() / p.z();
        const Eigen::Vector2d observed = image.points2D.at(element.point2D_idx);
        reprojection.push_back((observed - Eigen::Vector2d(u, v)).norm());
        const mvs::MatFile& depth = depths.at(element.image_id);
        const int c0 = static_cast<int>(std::floor(u)), r0 = static_cast<int>(std::floor(v));
        if (c0 < 0 || r0 < 0 || c0 + 1 >= depth.width() || r0 + 1 >= depth.height()) {
          ++skipped;
          continue;
        }
        const double d00 = depth.at(r0, c0), d01 = depth.at(r0, c0 + 1), d10 = depth.at(r0 + 1, c0),
                     d11 = depth.at(r0 + 1, c0 + 1);
        const double lo = std::min({d00, d01, d10, d11}), hi = std::max({d00, d01, d10, d11});
        if (lo <= 0 || hi > 1.02 * lo) {  // background or a depth edge: interpolation is meaningless there
          ++skipped;
          continue;
        }
        const double a = u - c0, b = v - r0;
        const double gt = (1 - b) * ((1 - a) * d00 + a * d01) + b * ((1 - a) * d10 + a * d11);
        errors.push_back(std::abs(x.z() - gt) / gt);
      }
    }
    if (errors.empty()) throw std::runtime_error("no comparable track element");
    // Convention check without triangulation: back-project each keypoint of a track with the GT depth of its
    // image and project into the track's other images. Keypoints are taken at image coordinate x + offset;
    // the right convention (offset 0: COLMAP keypoints already count pixel centres as c + 0.5) gives the
    // smallest transfer error, a half-pixel slip shows as a larger one.
    auto gt_depth_at = [&](uint32_t image_id, double u, double v, double* out) {
      const mvs::MatFile& depth = depths.at(image_id);
      const int c0 = static_cast<int>(std::floor(u)), r0 = static_cast<int>(std::floor(v));
      if (c0 < 0 || r0 < 0 || c0 + 1 >= depth.width() || r0 + 1 >= depth.height()) return false;
      const double d[4] = {depth.at(r0, c0), depth.at(r0, c0 + 1), depth.at(r0 + 1, c0), depth.at(r0 + 1, c0 + 1)};
      const double lo = std::min({d[0], d[1], d[2], d[3]}), hi = std::max({d[0], d[1], d[2], d[3]});
      if (lo <= 0 || hi > 1.02 * lo) return false;
      const double a = u - c0, b = v - r0;
      // Inverse depth is affine on planes: interpolate it.
      *out = 1.0 / ((1 - b) * ((1 - a) / d[0] + a / d[1]) + b * ((1 - a) / d[2] + a / d[3]));
      return true;
    };
    for (const double offset : {0.0, -0.5, 0.5}) {
      std::vector<double> transfer;
      for (const auto& [point_id, point] : model.points3D) {
        for (size_t i = 0; i < point.track.size(); ++i) {
          const mvs::Image& a = model.images.at(point.track[i].image_id);
          const Eigen::Vector2d xa = a.points2D.at(point.track[i].point2D_idx) + Eigen::Vector2d::Constant(offset);
          double depth = 0;
          if (!gt_depth_at(a.image_id, xa.x(), xa.y(), &depth)) continue;
          const Eigen::Vector3d ray = model.cameras.at(a.camera_id).K().inverse() * Eigen::Vector3d(xa.x(), xa.y(), 1);
          const Eigen::Vector3d world = a.R().transpose() * (depth * ray - a.tvec);
          for (size_t j = 0; j < point.track.size(); ++j) {
            if (j == i) continue;
            const mvs::Image& b = model.images.at(point.track[j].image_id);
            const Eigen::Vector3d p = model.cameras.at(b.camera_id).K() * (b.R() * world + b.tvec);
            const Eigen::Vector2d xb = b.points2D.at(point.track[j].point2D_idx) + Eigen::Vector2d::Constant(offset);
            transfer.push_back((p.hnormalized() - xb).norm());
          }
        }
      }
      if (transfer.empty()) continue;
      std::sort(transfer.begin(), transfer.end());
      std::printf("GT transfer error with keypoints at x%+.1f: median %.4f px, 90%% %.4f px (%zu pairs)\n", offset,
                  transfer[transfer.size() / 2], transfer[transfer.size() * 9 / 10], transfer.size());
    }
    auto percentile = [](std::vector<double> values, double q) {
      std::sort(values.begin(), values.end());
      return values[std::min(values.size() - 1, static_cast<size_t>(q * values.size()))];
    };
    std::printf("points3D %zu, compared track elements %zu, skipped %d (edges / border)\n", model.points3D.size(),
                errors.size(), skipped);
    std::printf("relative depth error: median %.5f%%, 90%% %.5f%%, 99%% %.5f%%\n", 100 * percentile(errors, 0.5),
                100 * percentile(errors, 0.9), 100 * percentile(errors, 0.99));
    std::printf("reprojection error [px]: median %.4f, 90%% %.4f\n", percentile(reprojection, 0.5),
                percentile(reprojection, 0.9));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 1;
  }
  return 0;
}
