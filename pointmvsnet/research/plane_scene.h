// SPDX-License-Identifier: BSD-3-Clause
// The scene of benchmark_network and of the network's tests: a textured fronto-parallel plane seen by a reference
// camera at the origin and sources shifted sideways, rendered exactly with the plane homography (OpenCV
// warpPerspective of a real photo). A research tool: no product source includes it (tests/include_graph.sh).
#pragma once

#include "pointmvsnet/depth_estimator.h"

#include <Eigen/Dense>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace mvs {
namespace research {

inline cv::Mat LoadTexture() {
  for (const char* path : {"/usr/share/doc/opencv-doc/examples/data/baboon.jpg",
                           "/usr/lib/python3/dist-packages/skimage/data/astronaut.png"}) {
    cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
    if (!image.empty()) return image;
  }
  throw std::runtime_error("no test texture: install opencv-doc or python3-skimage");
}

struct PlaneScene {
  InputView reference;
  std::vector<InputView> sources;
  double plane_depth = 0;
};

// `baselines`: source camera centres (x, y) in the reference frame, in units of the plane depth.
inline PlaneScene RenderPlaneScene(int width, int height, double plane_depth,
                                   const std::vector<Eigen::Vector2d>& baselines, double focal_factor = 1.2) {
  const cv::Mat texture_image = LoadTexture();
  // The plane's texture covers twice the reference view, so that every source sees texture everywhere.
  cv::Mat texture;
  cv::resize(texture_image, texture, cv::Size(2 * width, 2 * height), 0, 0, cv::INTER_AREA);
  Eigen::Matrix3d K;
  K << focal_factor * width, 0, width / 2.0 - 0.3, 0, focal_factor * width, height / 2.0 + 0.2, 0, 0, 1;
  Eigen::Matrix3d texture_to_reference = Eigen::Matrix3d::Identity();
  texture_to_reference(0, 2) = -width / 2.0;
  texture_to_reference(1, 2) = -height / 2.0;
  auto render = [&](const Eigen::Vector3d& t) {
    // x_src ~ K (I + t n^T / Z) K^-1 x_ref for the plane n^T X = Z with n = (0, 0, 1).
    Eigen::Matrix3d H = K * (Eigen::Matrix3d::Identity() + t * Eigen::RowVector3d(0, 0, 1) / plane_depth) *
                        K.inverse() * texture_to_reference;
    cv::Mat M(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) M.at<double>(r, c) = H(r, c);
    cv::Mat image;
    cv::warpPerspective(texture, image, M, cv::Size(width, height), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    InputView view;
    view.image = image;
    view.width = width;
    view.height = height;
    view.K = K;
    view.R = Eigen::Matrix3d::Identity();
    view.t = t;
    return view;
  };
  PlaneScene scene;
  scene.plane_depth = plane_depth;
  scene.reference = render(Eigen::Vector3d::Zero());
  for (const Eigen::Vector2d& b : baselines) {
    // Centre c = (bx, by, 0) * depth, R = I: t = -c.
    scene.sources.push_back(render(Eigen::Vector3d(-b.x() * plane_depth, -b.y() * plane_depth, 0)));
  }
  return scene;
}

// The same scene in another world frame X' = Q X + s (the cameras see the same images).
inline PlaneScene MoveWorld(PlaneScene scene, const Eigen::Matrix3d& Q, const Eigen::Vector3d& s) {
  auto move = [&](InputView& view) {
    const Eigen::Matrix3d R = view.R * Q.transpose();
    view.t = view.t - R * s;
    view.R = R;
  };
  move(scene.reference);
  for (InputView& source : scene.sources) move(source);
  return scene;
}

// The same scene with every length multiplied by `factor`.
inline PlaneScene ScaleScene(PlaneScene scene, double factor) {
  scene.plane_depth *= factor;
  scene.reference.t *= factor;
  for (InputView& source : scene.sources) source.t *= factor;
  return scene;
}

}  // namespace research
}  // namespace mvs
