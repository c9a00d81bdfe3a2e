// Normal maps from depth maps, in the camera frame and facing the camera (n . ray < 0), as fusion expects.
#pragma once

#include "colmap_plugin/mat_file.h"

#include <Eigen/Core>

namespace mvs {

struct NormalMapOptions {
  // A neighbour whose depth differs from the centre's by more than this fraction lies across a depth edge
  // and is not used. A pixel with no usable neighbour horizontally or vertically gets a zero normal, which
  // makes fusion drop it.
  double max_relative_depth_difference = 0.05;

  void Check() const;
};

// `depth`: one channel, depth <= 0 invalid. `K`: intrinsics of the map's own pixels (ScaleIntrinsics when the
// map is smaller than its image). Returns a 3-channel map of unit normals (zero where none can be computed).
// Normals come from central differences of the back-projected neighbours, one-sided next to edges.
MatFile ComputeNormalMap(const MatFile& depth, const Eigen::Matrix3d& K, const NormalMapOptions& options = {});

// Sets the normal to zero wherever `depth` is invalid (<= 0); sizes must match.
void MaskNormalMap(const MatFile& depth, MatFile* normals);

}  // namespace mvs
