// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/camera_paths.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mvs {

namespace {

double Radians(double degrees) { return degrees * M_PI / 180.0; }

Eigen::Vector3d OnSphere(const Eigen::Vector3d& target, double radius, double azimuth, double elevation) {
  return target + radius * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                           std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
}

Eigen::Vector3d CatmullRom(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                           const Eigen::Vector3d& p3, double t) {
  const double t2 = t * t, t3 = t2 * t;
  return 0.5 * ((2.0 * p1) + (-p0 + p2) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3);
}

Eigen::Vector3d SplineAt(const std::vector<Eigen::Vector3d>& points, double u, bool closed) {
  const int n = static_cast<int>(points.size());
  const int segments = closed ? n : n - 1;
  double position = u * segments;
  int segment = std::min(static_cast<int>(std::floor(position)), segments - 1);
  const double t = position - segment;
  auto at = [&](int i) -> const Eigen::Vector3d& {
    if (closed) return points[((i % n) + n) % n];
    return points[std::clamp(i, 0, n - 1)];
  };
  return CatmullRom(at(segment - 1), at(segment), at(segment + 1), at(segment + 2), t);
}

}  // namespace

std::vector<CameraPose> RingPoses(int count, const Eigen::Vector3d& target, double radius, double elevation_deg,
                                  double swing_deg, double arc_deg, Random& random) {
  std::vector<CameraPose> poses;
  const bool full = arc_deg >= 359.999;
  const double phase = random.Uniform(0, 2 * M_PI);
  for (int i = 0; i < count; ++i) {
    const double fraction =
        full ? static_cast<double>(i) / count : (count > 1 ? static_cast<double>(i) / (count - 1) : 0.5);
    const double azimuth = phase + Radians(arc_deg) * fraction;
    const double elevation =
        Radians(elevation_deg + swing_deg * std::sin(4 * M_PI * fraction) + random.Uniform(-1.5, 1.5));
    const double r = radius * random.Uniform(0.95, 1.05);
    const Eigen::Vector3d jitter(random.Uniform(-1, 1), random.Uniform(-1, 1), random.Uniform(-1, 1));
    poses.push_back({OnSphere(target, r, azimuth, elevation), target + 0.04 * radius * jitter});
  }
  return poses;
}

std::vector<CameraPose> HemispherePoses(int count, const Eigen::Vector3d& target, double radius,
                                        double min_elevation_deg, double max_elevation_deg, Random& random) {
  std::vector<CameraPose> poses;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double z0 = std::sin(Radians(min_elevation_deg)), z1 = std::sin(Radians(max_elevation_deg));
  const double phase = random.Uniform(0, 2 * M_PI);
  for (int i = 0; i < count; ++i) {
    // Equal-area spacing: uniform in sin(elevation).
    const double z = z0 + (z1 - z0) * (count > 1 ? (i + 0.5) / count : 0.5);
    const double elevation = std::asin(z);
    const double azimuth = phase + golden * i;
    const Eigen::Vector3d jitter(random.Uniform(-1, 1), random.Uniform(-1, 1), random.Uniform(-1, 1));
    poses.push_back(
        {OnSphere(target, radius * random.Uniform(0.95, 1.05), azimuth, elevation), target + 0.04 * radius * jitter});
  }
  return poses;
}

std::vector<CameraPose> SplinePoses(int count, const std::vector<Eigen::Vector3d>& centers,
                                    const std::vector<Eigen::Vector3d>& targets, bool closed) {
  if (centers.size() < 2 || centers.size() != targets.size()) {
    throw std::runtime_error("SplinePoses needs at least two centre waypoints and as many targets");
  }
  std::vector<CameraPose> poses;
  for (int i = 0; i < count; ++i) {
    const double u = closed ? static_cast<double>(i) / count : (count > 1 ? static_cast<double>(i) / (count - 1) : 0.5);
    poses.push_back({SplineAt(centers, u, closed), SplineAt(targets, u, closed)});
  }
  return poses;
}

}  // namespace mvs
