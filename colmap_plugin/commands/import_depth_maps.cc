// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet import_depth_maps: takes depth maps from elsewhere (ground truth of a rendered scene,
// another MVS tool) into a workspace as COLMAP photometric maps with normals, so that the filters and
// `colmap stereo_fusion` run on them unchanged.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/formats/map_record.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/workspace.h"
#include "colmap_plugin/stereo/stereo_map_record.h"
#include "fusion_bridge/geometric_filter.h"
#include "fusion_bridge/map_camera.h"
#include "fusion_bridge/normals.h"

#include <filesystem>
#include <iostream>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "write <input_path>/<name>.bin depth maps as stereo/{depth,normal}_maps/<name>.photometric.bin";

namespace fs = std::filesystem;

int RunImportDepthMaps(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string workspace_path, input_path;
  bool overwrite = true;
  NormalMapOptions normals;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("workspace_path", po::value<std::string>(&workspace_path)->required(), "COLMAP dense workspace")
      ("input_path", po::value<std::string>(&input_path)->required(),
       "folder with one depth map <name>.bin per image (COLMAP matrix format, camera z, 0 = invalid)")
      ("overwrite", po::value<bool>(&overwrite)->default_value(overwrite), "replace existing photometric maps")
      ("NormalMap.window_radius", po::value<int>(&normals.window_radius)->default_value(normals.window_radius),
       "normals are plane fits over (2 r + 1)^2 pixels")
      ("NormalMap.window_step", po::value<int>(&normals.window_step)->default_value(normals.window_step),
       "every window_step-th row and column of the window enters the fit")
      ("NormalMap.max_relative_depth_difference",
       DoubleValue(&normals.max_relative_depth_difference),
       "neighbours beyond this relative depth jump are not used for normals");
  // clang-format on
  if (!ParseCommandOptions("import_depth_maps", kSummary, options, argc, argv)) return 0;
  normals.Check();
  const Workspace workspace(workspace_path, /*check_images=*/false);
  // Check every input before writing anything, so a bad file leaves the workspace as it was.
  std::vector<std::pair<const View*, MatFile>> maps;
  for (const View& view : workspace.views()) {
    const std::string path = (fs::path(input_path) / (view.name + ".bin")).string();
    if (!fs::exists(path)) {
      std::cout << "Ignoring image " << view.name << ": no " << path << std::endl;
      continue;
    }
    MatFile depth = ReadMatFile(path, 1);
    if (static_cast<int64_t>(depth.width()) * view.height != static_cast<int64_t>(depth.height()) * view.width ||
        depth.width() > view.width) {
      throw std::runtime_error(path + ": depth map is " + std::to_string(depth.width()) + "x" +
                               std::to_string(depth.height()) + " but image " + view.name + " is " +
                               std::to_string(view.width) + "x" + std::to_string(view.height) +
                               " (a map must have the image's size or a smaller one of the same aspect)");
    }
    maps.emplace_back(&view, std::move(depth));
  }
  if (maps.empty()) throw std::runtime_error(input_path + ": no depth map matches an image of the workspace");
  int written = 0;
  for (size_t i = 0; i < maps.size(); ++i) {
    const View& view = *maps[i].first;
    const std::string depth_path = workspace.DepthMapPath(view.name, "photometric");
    if (!overwrite && fs::exists(depth_path)) continue;
    std::cout << "Importing view " << i + 1 << " / " << maps.size() << " for " << view.name << std::endl;
    const MatFile& depth = maps[i].second;
    const MapCamera camera = MapCamera::FromView(view, depth.width(), depth.height());
    // The old depth map goes first and the new one comes last, after the record: a stopped import leaves no depth
    // map beside a record that does not describe it.
    fs::remove(depth_path);
    // What an earlier patch_match_stereo left of this view would be read beside the imported depth: its
    // confidence map and the geometric filter's further candidates.
    fs::remove(workspace.ConfidenceMapPath(view.name));
    fs::remove(workspace.DepthMapPath(view.name, kUnrefinedCandidateType));
    for (size_t k = 0; fs::exists(workspace.DepthMapPath(view.name, SweepCandidateType(k))); ++k) {
      fs::remove(workspace.DepthMapPath(view.name, SweepCandidateType(k)));
    }
    WriteMatFile(workspace.NormalMapPath(view.name, "photometric"), ComputeNormalMap(depth, camera.K, normals));
    WriteMapRecord(MapRecordPath(workspace, view.name),
                   ImportedMapRecord(fs::absolute(input_path).string(), depth.width(), depth.height()));
    WriteMatFile(depth_path, depth);
    ++written;
  }
  std::cout << "Imported " << written << " depth maps from " << input_path << std::endl;
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("import_depth_maps", RunImportDepthMaps, kSummary);

}  // namespace mvs
