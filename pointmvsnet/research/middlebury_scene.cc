// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/research/middlebury_scene.h"

#include "colmap_plugin/formats/sparse_model.h"

#include <Eigen/Core>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mvs {

namespace fs = std::filesystem;

MiddleburyScene ImportMiddleburyScene(const std::string& data_path, const std::string& output_path) {
  fs::path par;
  if (fs::is_directory(data_path)) {
    for (const auto& entry : fs::directory_iterator(data_path)) {
      const std::string name = entry.path().filename().string();
      if (name.size() > 8 && name.substr(name.size() - 8) == "_par.txt") par = entry.path();
    }
  }
  if (par.empty()) throw std::runtime_error(data_path + ": no *_par.txt camera file");
  std::ifstream in(par);
  std::string line;
  std::getline(in, line);  // the image count
  SparseModel model;
  std::vector<double> intrinsics;
  MiddleburyScene scene;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto fail = [&](const std::string& what) {
      throw std::runtime_error(par.string() + ": line " + std::to_string(number) + ": " + what);
    };
    std::istringstream words(line);
    std::string name;
    std::vector<double> v;
    words >> name;
    for (double x; words >> x;) v.push_back(x);
    if (v.size() != 21 || !words.eof()) fail("expected 22 fields (name, K, R, t)");
    const std::vector<double> k = {v[0], v[4], v[2], v[5]};  // fx fy cx cy
    if (intrinsics.empty()) {
      intrinsics = k;
      if (v[1] != 0 || v[3] != 0 || v[6] != 0 || v[7] != 0 || v[8] != 1) fail("K is not a pinhole without skew");
    } else if (k != intrinsics) {
      fail("intrinsics differ between images (one camera expected)");
    }
    Eigen::Matrix3d R;
    R << v[9], v[10], v[11], v[12], v[13], v[14], v[15], v[16], v[17];
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
      fail("R is not a rotation");
    }
    const fs::path image_path = fs::path(data_path) / name;
    const cv::Mat image = cv::imread(image_path.string(), cv::IMREAD_UNCHANGED);
    if (image.empty()) fail("cannot read the image " + image_path.string());
    if (scene.num_images == 0) {
      scene.width = image.cols;
      scene.height = image.rows;
    } else if (image.cols != scene.width || image.rows != scene.height) {
      fail(name + " is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + ", the first image " +
           std::to_string(scene.width) + "x" + std::to_string(scene.height));
    }
    Image view;
    view.image_id = static_cast<uint32_t>(++scene.num_images);
    view.camera_id = 1;
    view.name = name;
    view.SetPose(R, Eigen::Vector3d(v[18], v[19], v[20]));
    model.images[view.image_id] = view;
    fs::create_directories(fs::path(output_path) / "images");
    fs::copy_file(image_path, fs::path(output_path) / "images" / name, fs::copy_options::overwrite_existing);
  }
  if (scene.num_images == 0) throw std::runtime_error(par.string() + ": no image lines");
  model.cameras[1] =
      Camera::Pinhole(1, scene.width, scene.height, intrinsics[0], intrinsics[1], intrinsics[2], intrinsics[3]);
  WriteSparseModelText(model, (fs::path(output_path) / "sparse").string());
  return scene;
}

}  // namespace mvs
