// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet_research render_figure: panels side by side in one PNG, each a photograph, a point cloud drawn
// through a workspace camera, or a depth map in one colour scale shared by all depth panels (the documents'
// pictures come from scripts/make_pictures.sh, which calls this).
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/picture.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "one PNG of panels side by side: images, point clouds (PLY) through a workspace camera, depth maps (.bin)";

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int RunRenderFigure(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string panels_text, workspace_path, image_name, output_path;
  CloudDrawOptions draw;
  double depth_min = -1, depth_max = -1;
  bool colour_bar = true;
  std::string depth_unit;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("panels", po::value<std::string>(&panels_text)->required(),
       "caption=path;caption=path;... (path: .ply cloud, .bin depth map, else an image file)")
      ("workspace_path", po::value<std::string>(&workspace_path)->default_value(""),
       "workspace whose camera draws the clouds (needed for .ply panels)")
      ("image_name", po::value<std::string>(&image_name)->default_value(""), "that camera (empty = the first view)")
      ("output_path", po::value<std::string>(&output_path)->required(), "PNG to write")
      ("scale", po::value<double>(&draw.scale)->default_value(draw.scale), "cloud panels' size relative to the camera's")
      ("orbit_deg", po::value<double>(&draw.orbit_deg)->default_value(draw.orbit_deg),
       "cloud panels seen from a camera turned about the cloud's centre")
      ("splat_radius", po::value<int>(&draw.splat_radius)->default_value(draw.splat_radius), "pixels per point")
      ("depth_min", po::value<double>(&depth_min)->default_value(depth_min),
       "colour scale of the depth panels (-1: the 2nd and 98th percentiles of the first depth panel)")
      ("depth_max", po::value<double>(&depth_max)->default_value(depth_max), "")
      ("colour_bar", po::value<bool>(&colour_bar)->default_value(colour_bar),
       "a colour bar of the depth scale under the panels (when a depth panel is drawn)")
      ("depth_unit", po::value<std::string>(&depth_unit)->default_value(depth_unit),
       "unit written after the colour bar's values (the workspace's: e.g. m)");
  // clang-format on
  if (!ParseCommandOptions("render_figure", kSummary, options, argc, argv)) return 0;

  std::vector<std::pair<std::string, std::string>> specs;
  std::stringstream items(panels_text);
  std::string item;
  while (std::getline(items, item, ';')) {
    if (item.empty()) continue;
    const size_t equals = item.find('=');
    if (equals == std::string::npos || equals == 0 || equals + 1 == item.size()) {
      throw std::invalid_argument("render_figure: --panels item '" + item + "' is not caption=path");
    }
    specs.emplace_back(item.substr(0, equals), item.substr(equals + 1));
  }
  if (specs.empty()) throw std::invalid_argument("render_figure: --panels lists nothing");

  std::unique_ptr<Workspace> workspace;
  const View* view = nullptr;
  std::vector<std::pair<std::string, cv::Mat>> panels;
  for (const auto& [caption, path] : specs) {
    if (!std::filesystem::is_regular_file(path))
      throw std::runtime_error(path + ": no such file (panel '" + caption + "')");
    cv::Mat panel;
    if (EndsWith(path, ".ply")) {
      if (!workspace) {
        if (workspace_path.empty()) throw std::invalid_argument("render_figure: a .ply panel needs --workspace_path");
        workspace = std::make_unique<Workspace>(workspace_path, /*check_images=*/false);
        view = &workspace->view(image_name.empty() ? 0 : workspace->ViewIndex(image_name));
      }
      panel = DrawPointCloud(ReadPly(path), *view, draw);
    } else if (EndsWith(path, ".bin")) {
      const MatFile depth = ReadMatFile(path, 1);
      if (depth_min < 0 || depth_max < 0) std::tie(depth_min, depth_max) = DepthDisplayRange(depth);
      panel = DrawDepthMap(depth, depth_min, depth_max);
    } else {
      panel = cv::imread(path, cv::IMREAD_COLOR);
      if (panel.empty()) throw std::runtime_error(path + ": cannot read the image (panel '" + caption + "')");
    }
    panels.emplace_back(caption, panel);
  }
  cv::Mat figure = JoinPanels(panels);
  const bool any_depth =
      std::any_of(specs.begin(), specs.end(), [](const auto& spec) { return EndsWith(spec.second, ".bin"); });
  if (colour_bar && any_depth) {
    figure = StackCentred(figure, DrawColourBar(depth_min, depth_max, std::min(figure.cols, 480), depth_unit));
  }
  WritePicture(output_path, figure);
  std::cout << "Wrote " << output_path << " (" << figure.cols << "x" << figure.rows << ", " << panels.size()
            << " panels)" << std::endl;
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("render_figure", RunRenderFigure, kSummary);

}  // namespace mvs
