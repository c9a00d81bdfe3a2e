// SPDX-License-Identifier: BSD-3-Clause
#include "tests/e2e/e2e_support.h"

#include "colmap_plugin/formats/camera.h"
#include "colmap_plugin/formats/key_value_file.h"
#include "pointmvsnet/synthetic/scene_folder.h"
#include "pointmvsnet/synthetic/scene_generator.h"

#include <sys/wait.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace mvs {

namespace fs = std::filesystem;

int RunShell(const std::string& command, std::string* log) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot run: " + command);
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) log->append(buffer.data(), n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

E2EScene MakeE2EScene(const std::string& root, const std::string& kind, uint64_t seed, int num_views, int width,
                      int height) {
  E2EScene scene;
  scene.scene_path = (fs::path(root) / "scene").string();
  scene.workspace_path = (fs::path(root) / "dense").string();
  SceneOptions options;
  options.kind = kind;
  options.seed = seed;
  options.num_views = num_views;
  options.width = width;
  options.height = height;
  WriteSceneFolder(GenerateScene(options), scene.scene_path);
  const std::string script = std::string(MVS_SOURCE_ROOT) + "/scripts/sparse_from_known_poses.sh";
  const int status =
      RunShell("bash '" + script + "' '" + scene.scene_path + "' '" + scene.workspace_path + "'", &scene.sfm_log);
  if (status != 0) throw std::runtime_error("SfM script failed (" + std::to_string(status) + "):\n" + scene.sfm_log);
  scene.extent = KeyValueFileNumber(scene.workspace_path + "/gt/scene_info.txt", "extent");
  return scene;
}

MatFile ReadGroundTruthDepth(const Workspace& workspace, const std::string& name) {
  return ReadMatFile((fs::path(workspace.path()) / "gt" / "depth_maps" / (name + ".bin")).string(), 1);
}

std::vector<Eigen::Vector3f> GroundTruthVisibleCloud(const Workspace& workspace, int stride) {
  std::vector<Eigen::Vector3f> cloud;
  for (const View& view : workspace.views()) {
    const MatFile depth = ReadGroundTruthDepth(workspace, view.name);
    const PinholeCamera camera = view.ScaledTo(depth.width(), depth.height());
    for (int r = 0; r < depth.height(); r += stride) {
      for (int c = 0; c < depth.width(); c += stride) {
        const float d = depth.at(r, c);
        if (d > 0) cloud.push_back(camera.BackprojectToWorld(c, r, d).cast<float>());
      }
    }
  }
  return cloud;
}

}  // namespace mvs

namespace mvs {

std::string MakeSyntheticWorkspace(const std::string& root, const SyntheticWorkspaceOptions& options) {
  SceneOptions scene_options;
  scene_options.kind = options.kind;
  scene_options.seed = options.seed;
  scene_options.num_views = options.num_views;
  scene_options.width = options.width;
  scene_options.height = options.height;
  scene_options.ring_arc_deg = options.ring_arc_deg;
  const Scene scene = GenerateScene(scene_options);
  const std::string scene_path = (fs::path(root) / "scene").string();
  const std::string workspace = (fs::path(root) / "dense").string();
  WriteSceneFolder(scene, scene_path);
  fs::create_directories(workspace + "/stereo");
  fs::copy(scene_path + "/images", workspace + "/images", fs::copy_options::recursive);
  fs::copy(scene_path + "/gt", workspace + "/gt", fs::copy_options::recursive);

  SparseModel model = SceneSparseModel(scene);
  WriteSparseModelBinary(model, workspace + "/sparse");
  const Workspace cameras_only(workspace, /*check_images=*/false);
  std::vector<MatFile> depths;
  for (const View& view : cameras_only.views()) depths.push_back(ReadGroundTruthDepth(cameras_only, view.name));
  uint64_t next_id = 1;
  for (size_t v = 0; v < cameras_only.views().size(); ++v) {
    const View& view = cameras_only.view(v);
    const PinholeCamera camera = view.ScaledTo(depths[v].width(), depths[v].height());
    for (int r = options.point_stride / 2; r < depths[v].height(); r += options.point_stride) {
      for (int c = options.point_stride / 2; c < depths[v].width(); c += options.point_stride) {
        const float d = depths[v].at(r, c);
        if (d <= 0) continue;
        const Eigen::Vector3d world = camera.BackprojectToWorld(c, r, d);
        Point3D point;
        point.point3D_id = next_id;
        point.xyz = world;
        for (size_t o = 0; o < cameras_only.views().size(); ++o) {
          const View& other = cameras_only.view(o);
          const PinholeCamera other_camera = other.ScaledTo(depths[o].width(), depths[o].height());
          const Eigen::Vector3d p = other_camera.ProjectWorld(world);
          const int oc = static_cast<int>(std::lround(p.x())), orow = static_cast<int>(std::lround(p.y()));
          if (p.z() <= 0 || oc < 0 || orow < 0 || oc >= depths[o].width() || orow >= depths[o].height()) continue;
          const float od = depths[o].at(orow, oc);
          if (od <= 0 || std::abs(od - p.z()) > 0.01 * p.z()) continue;  // occluded there
          Image& image = model.images.at(other.image_id);
          point.track.push_back({other.image_id, static_cast<uint32_t>(image.points2D.size())});
          image.points2D.emplace_back(p.x() + 0.5, p.y() + 0.5);
          image.point3D_ids.push_back(static_cast<int64_t>(next_id));
        }
        if (point.track.size() >= 2) {
          model.points3D[next_id] = point;
        } else if (!point.track.empty()) {
          // Keep the model consistent: drop the lone observation again.
          Image& image = model.images.at(point.track[0].image_id);
          image.points2D.pop_back();
          image.point3D_ids.pop_back();
        }
        ++next_id;
      }
    }
  }
  WriteSparseModelBinary(model, workspace + "/sparse");
  std::vector<PatchMatchEntry> entries;
  for (const View& view : cameras_only.views()) {
    PatchMatchEntry entry;
    entry.reference = view.name;
    entry.auto_count = options.auto_count;
    entries.push_back(entry);
  }
  WritePatchMatchConfig(workspace + "/stereo/patch-match.cfg", entries);
  return workspace;
}

}  // namespace mvs
