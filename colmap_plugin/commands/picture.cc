// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/commands/picture.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace mvs {

cv::Mat DrawPointCloud(const PlyData& cloud, const View& view, const CloudDrawOptions& options, size_t* num_drawn) {
  if (!(options.scale > 0) || options.splat_radius < 0) throw std::invalid_argument("DrawPointCloud: bad options");
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& v : cloud.vertices) centre += v.cast<double>();
  if (!cloud.vertices.empty()) centre /= static_cast<double>(cloud.vertices.size());
  const Eigen::Vector3d axis = view.R.transpose() * Eigen::Vector3d(0, 1, 0);
  const Eigen::Matrix3d orbit = Eigen::AngleAxisd(options.orbit_deg * M_PI / 180.0, axis).toRotationMatrix();
  const int width = static_cast<int>(std::lround(view.width * options.scale));
  const int height = static_cast<int>(std::lround(view.height * options.scale));
  Eigen::Matrix3d K = view.K;
  K.row(0) *= options.scale;
  K.row(1) *= options.scale;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat zbuffer(height, width, CV_32F, cv::Scalar(std::numeric_limits<float>::max()));
  size_t drawn = 0;
  const int radius = options.splat_radius;
  for (size_t i = 0; i < cloud.vertices.size(); ++i) {
    const Eigen::Vector3d world = centre + orbit * (cloud.vertices[i].cast<double>() - centre);
    const Eigen::Vector3d x = view.R * world + view.t;
    if (x.z() <= 0) continue;
    const Eigen::Vector3d p = K * x;
    const int c = static_cast<int>(std::lround(p.x() / p.z())), r = static_cast<int>(std::lround(p.y() / p.z()));
    const cv::Vec3b colour = cloud.colors.empty()
                                 ? cv::Vec3b(80, 80, 80)
                                 : cv::Vec3b(cloud.colors[i][2], cloud.colors[i][1], cloud.colors[i][0]);
    bool any = false;
    for (int dr = -radius; dr <= radius; ++dr) {
      for (int dc = -radius; dc <= radius; ++dc) {
        const int rr = r + dr, cc = c + dc;
        if (rr < 0 || cc < 0 || rr >= height || cc >= width) continue;
        if (x.z() < zbuffer.at<float>(rr, cc)) {
          zbuffer.at<float>(rr, cc) = static_cast<float>(x.z());
          image.at<cv::Vec3b>(rr, cc) = colour;
          any = true;
        }
      }
    }
    drawn += any;
  }
  if (num_drawn != nullptr) *num_drawn = drawn;
  return image;
}

std::pair<double, double> DepthDisplayRange(const MatFile& depth) {
  std::vector<float> valid;
  for (int r = 0; r < depth.height(); ++r)
    for (int c = 0; c < depth.width(); ++c)
      if (depth.at(r, c) > 0) valid.push_back(depth.at(r, c));
  if (valid.empty()) return {0.0, 1.0};
  std::sort(valid.begin(), valid.end());
  const double low = valid[valid.size() * 2 / 100], high = valid[std::min(valid.size() - 1, valid.size() * 98 / 100)];
  return {low, high > low ? high : low + 1e-6};
}

cv::Mat DrawDepthMap(const MatFile& depth, double depth_min, double depth_max, cv::Size size) {
  if (!(depth_max > depth_min)) throw std::invalid_argument("DrawDepthMap: depth_max must exceed depth_min");
  cv::Mat levels(depth.height(), depth.width(), CV_8U), invalid(depth.height(), depth.width(), CV_8U);
  for (int r = 0; r < depth.height(); ++r) {
    for (int c = 0; c < depth.width(); ++c) {
      const double d = depth.at(r, c);
      invalid.at<uint8_t>(r, c) = d > 0 ? 0 : 255;
      const double t = std::clamp((d - depth_min) / (depth_max - depth_min), 0.0, 1.0);
      levels.at<uint8_t>(r, c) = static_cast<uint8_t>(std::lround(255.0 * t));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(levels, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(255, 255, 255), invalid);
  if (!size.empty() && size != colour.size()) cv::resize(colour, colour, size, 0, 0, cv::INTER_NEAREST);
  return colour;
}

cv::Mat JoinPanels(const std::vector<std::pair<std::string, cv::Mat>>& panels) {
  if (panels.empty()) throw std::invalid_argument("JoinPanels: no panels");
  const int height = panels.front().second.rows;
  constexpr int kCaption = 26, kGap = 6;
  std::vector<cv::Mat> columns;
  for (const auto& [caption, panel] : panels) {
    cv::Mat scaled;
    const int width = std::max(1, static_cast<int>(std::lround(panel.cols * static_cast<double>(height) / panel.rows)));
    cv::resize(panel, scaled, cv::Size(width, height), 0, 0, cv::INTER_AREA);
    if (scaled.channels() == 1) cv::cvtColor(scaled, scaled, cv::COLOR_GRAY2BGR);
    cv::Mat column(height + kCaption, width + kGap, CV_8UC3, cv::Scalar(255, 255, 255));
    scaled.copyTo(column(cv::Rect(0, kCaption, width, height)));
    cv::putText(column, caption, cv::Point(4, kCaption - 8), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    columns.push_back(column);
  }
  cv::Mat joined;
  cv::hconcat(columns, joined);
  return joined;
}

cv::Mat DrawColourBar(double depth_min, double depth_max, int width, const std::string& unit) {
  if (!(depth_max > depth_min)) throw std::invalid_argument("DrawColourBar: depth_max must exceed depth_min");
  constexpr int kMargin = 40, kBar = 14, kLabels = 22;
  width = std::max(width, 3 * kMargin);
  const int bar_width = width - 2 * kMargin;
  cv::Mat levels(1, bar_width, CV_8U);
  for (int c = 0; c < bar_width; ++c)
    levels.at<uint8_t>(0, c) = static_cast<uint8_t>(std::lround(255.0 * c / (bar_width - 1)));
  cv::Mat colour;
  cv::applyColorMap(levels, colour, cv::COLORMAP_TURBO);
  cv::resize(colour, colour, cv::Size(bar_width, kBar), 0, 0, cv::INTER_NEAREST);
  cv::Mat bar(kBar + kLabels + 4, width, CV_8UC3, cv::Scalar(255, 255, 255));
  colour.copyTo(bar(cv::Rect(kMargin, 2, bar_width, kBar)));
  for (const double t : {0.0, 0.5, 1.0}) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.3g%s%s", depth_min + t * (depth_max - depth_min), unit.empty() ? "" : " ",
                  unit.c_str());
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline);
    const int x = kMargin + static_cast<int>(std::lround(t * (bar_width - 1))) - size.width / 2;
    cv::putText(bar, text, cv::Point(std::clamp(x, 0, width - size.width), kBar + 2 + kLabels - 6),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return bar;
}

cv::Mat StackCentred(const cv::Mat& top, const cv::Mat& bottom) {
  const int width = std::max(top.cols, bottom.cols);
  cv::Mat stacked(top.rows + bottom.rows, width, CV_8UC3, cv::Scalar(255, 255, 255));
  top.copyTo(stacked(cv::Rect((width - top.cols) / 2, 0, top.cols, top.rows)));
  bottom.copyTo(stacked(cv::Rect((width - bottom.cols) / 2, top.rows, bottom.cols, bottom.rows)));
  return stacked;
}

void WritePicture(const std::string& path, const cv::Mat& picture) {
  const std::filesystem::path out(path);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  if (!cv::imwrite(path, picture)) throw std::runtime_error(path + ": cannot write the image");
}

}  // namespace mvs
