// SPDX-License-Identifier: BSD-3-Clause
// Renders a view of a synthetic scene: a supersampled colour image and exact depth / normals.
//
// Conventions (COLMAP's): depth-map pixel (c, r) is the surface hit by the ray through K^-1 [c, r, 1]
// (integer image coordinates, no +0.5), depth = camera z, 0 where no surface. Colour pixel (c, r) covers
// [c, c+1) x [r, r+1) in image coordinates (its centre is c + 0.5, as SIFT and triangulation assume) and
// averages s x s samples at c + (i + 0.5) / s.
#pragma once

#include "pointmvsnet/synthetic/scene.h"

#include <opencv2/core.hpp>

namespace mvs {

struct RenderOptions {
  int supersampling = 3;
  double noise_sigma = 0.0;  // 8-bit units
  double blur_sigma = 0.0;   // pixels
  bool render_image = true;
  bool render_depth = true;  // depth and normals

  static RenderOptions FromScene(const SceneOptions& options);
};

struct RenderedView {
  cv::Mat image;    // CV_8UC3, BGR
  cv::Mat depth;    // CV_32FC1, camera z, 0 where no surface
  cv::Mat normals;  // CV_32FC3, unit camera-frame normal facing the camera (n . ray < 0), 0 where no surface
};

// Uses the scene's own options (supersampling, noise, blur).
RenderedView RenderView(const Scene& scene, const SceneCamera& camera);
RenderedView RenderView(const Scene& scene, const SceneCamera& camera, const RenderOptions& options);

}  // namespace mvs
