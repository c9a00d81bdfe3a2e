// SPDX-License-Identifier: BSD-3-Clause
// Pictures for users who look before they read, and for the documents: a point cloud drawn through a
// workspace camera (z-buffered splats), a depth map in a colour map, and panels side by side with captions.
#pragma once

#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/ply.h"
#include "colmap_plugin/formats/workspace.h"

#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

namespace mvs {

struct CloudDrawOptions {
  double scale = 1.0;      // picture size relative to the camera's
  double orbit_deg = 0.0;  // the camera turned about the cloud's centre, around its vertical axis
  int splat_radius = 1;    // pixels around each point
};

// White background; points without colours are grey. `num_drawn` gets the points that reached a pixel.
cv::Mat DrawPointCloud(const PlyData& cloud, const View& view, const CloudDrawOptions& options,
                       size_t* num_drawn = nullptr);

// Depths in [depth_min, depth_max] through the turbo colour map (near = blue), invalid (<= 0) white, resized
// (nearest) to `size` when it is not empty.
cv::Mat DrawDepthMap(const MatFile& depth, double depth_min, double depth_max, cv::Size size = {});

// The 2nd and 98th percentiles of the valid depths (for one colour scale over several maps).
std::pair<double, double> DepthDisplayRange(const MatFile& depth);

// The depth panels' key: the turbo scale from depth_min (left) to depth_max, `width` pixels wide, with the two
// ends and the middle written under it (three significant digits, followed by `unit`), on white.
cv::Mat DrawColourBar(double depth_min, double depth_max, int width, const std::string& unit = "");

// `bottom` centred under `top` on white (the figure and its colour bar).
cv::Mat StackCentred(const cv::Mat& top, const cv::Mat& bottom);

// Panels left to right, each under its caption, scaled to the first panel's height.
cv::Mat JoinPanels(const std::vector<std::pair<std::string, cv::Mat>>& panels);

// Writes `picture` as a PNG (or whatever the extension says), creating the folder; throws naming the path.
void WritePicture(const std::string& path, const cv::Mat& picture);

}  // namespace mvs
