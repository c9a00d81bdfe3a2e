// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet render_point_cloud: a picture (PNG) of a point cloud seen through one of the
// workspace's cameras, with a z-buffer and small splats, to look at fused.ply without a viewer.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/picture.h"
#include "colmap_plugin/formats/ply.h"
#include "colmap_plugin/formats/workspace.h"

#include <iostream>

namespace mvs {
namespace {

constexpr const char* kSummary = "draw a point cloud (PLY) through a workspace camera into a PNG";

int RunRenderPointCloud(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string input_path, workspace_path, image_name, output_path;
  double scale = 1.0, orbit_deg = 0.0;
  int splat_radius = 1;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("input_path", po::value<std::string>(&input_path)->required(), "point cloud (PLY with colours)")
      ("workspace_path", po::value<std::string>(&workspace_path)->required(), "workspace whose camera to use")
      ("image_name", po::value<std::string>(&image_name)->default_value(""), "camera (empty = the first view)")
      ("output_path", po::value<std::string>(&output_path)->required(), "PNG to write")
      ("scale", po::value<double>(&scale)->default_value(scale), "image size relative to the camera's")
      ("orbit_deg", po::value<double>(&orbit_deg)->default_value(orbit_deg),
       "turn the camera about the cloud's centre (vertical axis of the camera) to see it from aside")
      ("splat_radius", po::value<int>(&splat_radius)->default_value(splat_radius), "pixels per point");
  // clang-format on
  if (!ParseCommandOptions("render_point_cloud", kSummary, options, argc, argv)) return 0;
  if (!(scale > 0) || splat_radius < 0) throw std::runtime_error("render_point_cloud: bad --scale or --splat_radius");
  const Workspace workspace(workspace_path, /*check_images=*/false);
  const View& view = workspace.view(image_name.empty() ? 0 : workspace.ViewIndex(image_name));
  const PlyData cloud = ReadPly(input_path);
  if (cloud.vertices.empty()) throw std::runtime_error(input_path + ": the point cloud is empty");

  CloudDrawOptions draw;
  draw.scale = scale;
  draw.orbit_deg = orbit_deg;
  draw.splat_radius = splat_radius;
  size_t drawn = 0;
  const cv::Mat image = DrawPointCloud(cloud, view, draw, &drawn);
  WritePicture(output_path, image);
  std::cout << "Drew " << drawn << " of " << cloud.vertices.size() << " points through camera " << view.name << " into "
            << output_path << std::endl;
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("render_point_cloud", RunRenderPointCloud, kSummary);

}  // namespace mvs
