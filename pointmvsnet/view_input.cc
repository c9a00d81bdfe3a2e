// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/view_input.h"

#include "pointmvsnet/network/feature_net.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mvs {
namespace {

int PaddedSize(int size) { return (size + 63) / 64 * 64; }

}  // namespace

PreparedView PrepareView(const InputView& view, int max_image_size, const torch::Device& device) {
  if (view.image.empty()) throw std::invalid_argument("PrepareView: empty image");
  cv::Mat rgb;
  const int channels = view.image.channels();
  if (channels == 3)
    cv::cvtColor(view.image, rgb, cv::COLOR_BGR2RGB);
  else if (channels == 1)
    cv::cvtColor(view.image, rgb, cv::COLOR_GRAY2RGB);
  else if (channels == 4)
    cv::cvtColor(view.image, rgb, cv::COLOR_BGRA2RGB);
  else
    throw std::invalid_argument("PrepareView: images must have 1, 3 or 4 channels");
  rgb.convertTo(rgb, CV_32F);
  PreparedView prepared;
  prepared.original_width = view.image.cols;
  prepared.original_height = view.image.rows;
  const cv::Size size = NetworkImageSize(view.image.cols, view.image.rows, max_image_size);
  prepared.width = size.width;
  prepared.height = size.height;
  if (size != rgb.size()) {
    const bool shrink = size.width < rgb.cols;
    cv::resize(rgb, rgb, size, 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  const int Hp = PaddedSize(size.height), Wp = PaddedSize(size.width);
  torch::Tensor image =
      torch::from_blob(rgb.data, {size.height, size.width, 3}, torch::kFloat32).permute({2, 0, 1}).unsqueeze(0);
  image = torch::constant_pad_nd(image, {0, Wp - size.width, 0, Hp - size.height}, 0.0);
  prepared.image = NormalizeImage(image, size.width, size.height).to(device);

  const Eigen::Matrix3d K = ScaleIntrinsics(view.K, view.image.cols, view.image.rows, size.width, size.height);
  auto to_tensor = [&](const double* data, std::vector<int64_t> shape, bool row_major_3x3) {
    torch::Tensor t = torch::empty(shape, torch::kFloat64);
    double* out = t.data_ptr<double>();
    if (row_major_3x3) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) out[r * 3 + c] = data[c * 3 + r];  // Eigen is column-major
    } else {
      for (int i = 0; i < 3; ++i) out[i] = data[i];
    }
    return t.to(device);
  };
  prepared.camera.K = to_tensor(K.data(), {1, 3, 3}, true);
  prepared.camera.R = to_tensor(view.R.data(), {1, 3, 3}, true);
  prepared.camera.t = to_tensor(view.t.data(), {1, 3}, false);
  prepared.camera.extent =
      torch::tensor({static_cast<float>(size.width), static_cast<float>(size.height)}).view({1, 2}).to(device);
  return prepared;
}

torch::Tensor PrepareMap(const cv::Mat& map, const PreparedView& view, bool nearest) {
  if (map.cols != view.original_width || map.rows != view.original_height)
    throw std::invalid_argument("PrepareMap: the map must have the size of its image");
  cv::Mat values;
  map.convertTo(values, CV_32F);
  if (values.channels() != 1) throw std::invalid_argument("PrepareMap: maps must have one channel");
  if (values.cols != view.width || values.rows != view.height)
    cv::resize(values, values, cv::Size(view.width, view.height), 0, 0, nearest ? cv::INTER_NEAREST : cv::INTER_LINEAR);
  const int Hp = view.image.size(2), Wp = view.image.size(3);
  torch::Tensor tensor = torch::from_blob(values.data, {1, 1, view.height, view.width}, torch::kFloat32).clone();
  return torch::constant_pad_nd(tensor, {0, Wp - view.width, 0, Hp - view.height}, 0.0).to(view.image.device());
}

ModelInput BatchInput(const std::vector<std::vector<PreparedView>>& samples, const std::vector<double>& depth_min,
                      const std::vector<double>& depth_max) {
  if (samples.empty()) throw std::invalid_argument("BatchInput: no samples");
  const size_t views = samples[0].size();
  ModelInput input;
  for (size_t v = 0; v < views; ++v) {
    std::vector<torch::Tensor> images, K, R, t, extent;
    for (const auto& sample : samples) {
      if (sample.size() != views) throw std::invalid_argument("BatchInput: samples need the same number of views");
      images.push_back(sample[v].image);
      K.push_back(sample[v].camera.K);
      R.push_back(sample[v].camera.R);
      t.push_back(sample[v].camera.t);
      extent.push_back(sample[v].camera.extent);
    }
    input.images.push_back(torch::cat(images, 0));
    input.cameras.push_back({torch::cat(K, 0), torch::cat(R, 0), torch::cat(t, 0), torch::cat(extent, 0)});
  }
  const torch::Device device = input.images[0].device();
  input.depth_min = torch::tensor(depth_min, torch::kFloat64).to(device);
  input.depth_max = torch::tensor(depth_max, torch::kFloat64).to(device);
  return input;
}

}  // namespace mvs
