// SPDX-License-Identifier: BSD-3-Clause
// The one pinhole camera of the project and its two pixel rules.
//
// A camera: x_cam = R x_world + t (world-to-camera, as COLMAP's images.txt), pixel = K x_cam / z; integer pixel
// coordinates are pixel centres and depth is the camera z.
//
// Cameras at another size: pixel (c, r) of a w x h map of a W x H image is image coordinate (c W / w, r H / h),
// no half-pixel shift, so K scales by diag(w / W, h / H, 1). This is COLMAP's rule (its stereo and fusion scale K
// so), which is why a map smaller than its image fuses in `colmap stereo_fusion` where it was computed.
//
// Values at another size: an image or map resampled from m to n pixels a side keeps the pixel areas aligned, so
// pixel c takes the source's coordinate (c + 0.5) m / n - 0.5 (SourceCoordinate), its nearest pixel for values
// that must not be blended (NearestSourcePixel). This is how cv::resize shrinks the images the network and the
// sweeps see, so a map computed on a shrunk image and resampled back to the image's size lands on the content it
// was computed from.
#pragma once

#include <Eigen/Core>

#include <algorithm>

namespace mvs {

struct PinholeCamera {
  int width = 0;  // of the image or map the camera's pixels belong to
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // world-to-camera
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d Center() const { return -R.transpose() * t; }
  // 3x4 projection K [R | t].
  Eigen::Matrix<double, 3, 4> P() const;
  // The same camera for a width x height map or image of the same view (K scaled as the header says).
  // Throws std::runtime_error unless both sizes are positive.
  PinholeCamera ScaledTo(int new_width, int new_height) const;

  // Camera-frame point of pixel (col, row) at z = depth.
  Eigen::Vector3d BackprojectToCamera(double col, double row, double depth) const;
  Eigen::Vector3d BackprojectToWorld(double col, double row, double depth) const;
  // Pixel coordinates (col, row) and depth z of a world point; z <= 0 is behind the camera.
  Eigen::Vector3d ProjectWorld(const Eigen::Vector3d& world) const;
};

// Intrinsics of a map_width x map_height map of an image_width x image_height image: diag(w / W, h / H, 1) K.
// Throws std::runtime_error unless all sizes are positive.
Eigen::Matrix3d ScaleIntrinsics(const Eigen::Matrix3d& K, int image_width, int image_height, int map_width,
                                int map_height);

// Source coordinate of pixel `pixel` of a resampled row or column, `scale` = source size / new size.
inline double SourceCoordinate(int pixel, double scale) { return (pixel + 0.5) * scale - 0.5; }

// The source pixel nearest to SourceCoordinate: the source pixel whose area holds the new pixel's centre.
inline int NearestSourcePixel(int pixel, int source_size, int size) {
  return std::min(source_size - 1, static_cast<int>((pixel + 0.5) * source_size / size));
}

// One row-major plane of source_width x source_height values resampled to width x height by NearestSourcePixel:
// the one nearest-neighbour resampler of maps (depth, confidence, labels), whatever holds them.
void ResampleNearest(const float* source, int source_width, int source_height, float* out, int width, int height);

}  // namespace mvs
