// SPDX-License-Identifier: BSD-3-Clause
// Camera placements for synthetic scenes: DTU-like rings and hemispheres around a target, and smooth free
// paths through waypoints. A pose is a centre and a point it looks at (world +z up).
#pragma once

#include "pointmvsnet/synthetic/random.h"

#include <Eigen/Core>

#include <vector>

namespace mvs {

struct CameraPose {
  Eigen::Vector3d center;
  Eigen::Vector3d target;
};

// `count` cameras on a ring around `target` spread evenly over `arc_deg` of azimuth (360 = full circle), at
// `radius`, elevation `elevation_deg` swinging by +-`swing_deg` twice around the ring (vertical baseline, like
// DTU's rows), with small random jitter of radius and aim.
std::vector<CameraPose> RingPoses(int count, const Eigen::Vector3d& target, double radius, double elevation_deg,
                                  double swing_deg, double arc_deg, Random& random);

// `count` cameras spread evenly (Fibonacci spiral) over the spherical cap between two elevations.
std::vector<CameraPose> HemispherePoses(int count, const Eigen::Vector3d& target, double radius,
                                        double min_elevation_deg, double max_elevation_deg, Random& random);

// `count` poses at equal parameter steps along Catmull-Rom splines through the centre and target waypoints
// (both lists of the same length >= 2). `closed` joins the last waypoint back to the first.
std::vector<CameraPose> SplinePoses(int count, const std::vector<Eigen::Vector3d>& centers,
                                    const std::vector<Eigen::Vector3d>& targets, bool closed);

}  // namespace mvs
