// SPDX-License-Identifier: BSD-3-Clause
// Exact Euclidean distance from a point to a triangle (its closest point may lie inside, on an edge or a corner).
#pragma once

#include <Eigen/Core>

namespace mvs {

Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c);

inline double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  return (p - ClosestPointOnTriangle(p, a, b, c)).norm();
}

}  // namespace mvs
