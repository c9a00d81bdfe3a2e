// SPDX-License-Identifier: BSD-3-Clause
// Test helper: writes views of a rendered TrainingSample as one two-view sample folder in the layout of the real
// sets in ../shared/data (images/, gt_depth/ as 16-bit PNG with an optional scale.txt, sparse/ as COLMAP text), so
// that tests of real_scenes.h, train and evaluate_network read exact ground truth through the real readers.
#pragma once

#include "colmap_plugin/formats/sparse_model.h"
#include "pointmvsnet/training/trainer.h"
#include "pointmvsnet/training/training_data.h"

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace mvs {

// Sample 0 of a rendered facade (validation split, base seed `seed`): a reference and num_views - 1 sources with
// exact ground truth, the raw material of the folders below.
inline TrainingSample RenderedFacadeSample(int width, int height, int num_views, uint64_t seed, int supersampling = 2) {
  TrainingDataOptions data;
  data.width = width;
  data.height = height;
  data.num_views = num_views;
  data.kinds = {"facade"};
  data.supersampling = supersampling;
  TrainingSampleGenerator generator(data, DataSplit::kValidation, seed);
  return generator.Sample(0);
}

struct RealSampleFolderOptions {
  double metres = 10.0;      // the sample's deepest reference pixel, in metres after scaling
  double png_step = 0.001;   // depth per PNG unit
  bool write_scale = false;  // gt_depth/scale.txt (else the reader assumes millimetres)
  double turn_deg = 0;       // the second view's pose turned about its centre (a mis-registered pose)
};

// Views `a` and `b` of `sample` (0 = the reference, s = source s - 1) as folder `dir` (0000.png, 0001.png).
inline void WriteRealSampleFolder(const std::string& dir, const TrainingSample& sample, int a, int b,
                                  const RealSampleFolderOptions& options = {}) {
  double max_depth = 0;
  cv::minMaxLoc(sample.depth, nullptr, &max_depth);
  const double scale = options.metres / max_depth;
  for (const char* sub : {"/images", "/gt_depth", "/sparse"}) std::filesystem::create_directories(dir + sub);
  if (options.write_scale) std::ofstream(dir + "/gt_depth/scale.txt") << options.png_step << "\n";
  SparseModel model;
  const Eigen::Matrix3d& K = sample.reference.K;
  model.cameras[1] = Camera::Pinhole(1, sample.depth.cols, sample.depth.rows, K(0, 0), K(1, 1), K(0, 2), K(1, 2));
  auto view = [&](int i) -> const InputView& { return i == 0 ? sample.reference : sample.sources.at(i - 1); };
  auto depth = [&](int i) -> const cv::Mat& { return i == 0 ? sample.depth : sample.source_depths.at(i - 1); };
  const int frames[2] = {a, b};
  for (int i = 0; i < 2; ++i) {
    const std::string stem = i == 0 ? "0000" : "0001";
    if (!cv::imwrite(dir + "/images/" + stem + ".png", view(frames[i]).image))
      throw std::runtime_error(dir + ": cannot write an image");
    cv::Mat png;
    depth(frames[i]).convertTo(png, CV_16U, scale / options.png_step);
    if (!cv::imwrite(dir + "/gt_depth/" + stem + ".png", png)) throw std::runtime_error(dir + ": cannot write depth");
    Image image;
    image.image_id = i + 1;
    image.camera_id = 1;
    image.name = stem + ".png";
    Eigen::Matrix3d R = view(frames[i]).R;
    Eigen::Vector3d t = scale * view(frames[i]).t;
    if (i == 1 && options.turn_deg != 0) {
      const Eigen::Matrix3d turn =
          Eigen::AngleAxisd(options.turn_deg * M_PI / 180, Eigen::Vector3d(0.2, 1, 0.3).normalized())
              .toRotationMatrix();
      R = turn * R;
      t = turn * t;
    }
    image.SetPose(R, t);
    model.images[image.image_id] = image;
  }
  WriteSparseModelText(model, dir + "/sparse");
}

}  // namespace mvs
