// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/import_depth_maps.h"

#include "colmap_plugin/formats/camera.h"
#include "colmap_plugin/formats/map_kinds.h"
#include "colmap_plugin/formats/map_record.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/stereo/stereo_map_record.h"

#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace mvs {

namespace fs = std::filesystem;

int ImportDepthMaps(const Workspace& workspace, const std::string& input_path, bool overwrite,
                    const NormalMapOptions& normals) {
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
    const std::string depth_path = workspace.DepthMapPath(view.name, kPhotometricMapKind);
    if (!overwrite && fs::exists(depth_path)) continue;
    std::cout << "Importing view " << i + 1 << " / " << maps.size() << " for " << view.name << std::endl;
    const MatFile& depth = maps[i].second;
    const PinholeCamera camera = view.ScaledTo(depth.width(), depth.height());
    // The old depth map goes first and the new one comes last, after the record: a stopped import leaves no depth
    // map beside a record that does not describe it.
    fs::remove(depth_path);
    // What an earlier patch_match_stereo left of this view would be read beside the imported depth: its
    // confidence map and the geometric filter's further candidates.
    fs::remove(workspace.ConfidenceMapPath(view.name));
    for (const std::string& kind : CandidateMapKinds(0)) fs::remove(workspace.DepthMapPath(view.name, kind));
    for (size_t k = 0; fs::exists(workspace.DepthMapPath(view.name, SweepMapKind(k))); ++k) {
      fs::remove(workspace.DepthMapPath(view.name, SweepMapKind(k)));
    }
    WriteMatFile(workspace.NormalMapPath(view.name, kPhotometricMapKind), ComputeNormalMap(depth, camera.K, normals));
    WriteMapRecord(MapRecordPath(workspace, view.name),
                   ImportedMapRecord(fs::absolute(input_path).string(), depth.width(), depth.height()));
    WriteMatFile(depth_path, depth);
    ++written;
  }
  return written;
}

}  // namespace mvs
