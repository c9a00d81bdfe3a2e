#include "tests/e2e/e2e_support.h"

#include "fusion_bridge/map_camera.h"
#include "pointmvsnet/synthetic/scene_folder.h"
#include "pointmvsnet/synthetic/scene_generator.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>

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

double ReadSceneInfoValue(const std::string& path, const std::string& key) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error(path + ": cannot open");
  std::string line;
  while (std::getline(file, line)) {
    std::istringstream stream(line);
    std::string name;
    double value;
    if (stream >> name && name == key && stream >> value) return value;
  }
  throw std::runtime_error(path + ": no '" + key + "' entry");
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
  scene.extent = ReadSceneInfoValue(scene.workspace_path + "/gt/scene_info.txt", "extent");
  return scene;
}

MatFile ReadGroundTruthDepth(const Workspace& workspace, const std::string& name) {
  return ReadMatFile((fs::path(workspace.path()) / "gt" / "depth_maps" / (name + ".bin")).string(), 1);
}

std::vector<Eigen::Vector3f> GroundTruthVisibleCloud(const Workspace& workspace, int stride) {
  std::vector<Eigen::Vector3f> cloud;
  for (const View& view : workspace.views()) {
    const MatFile depth = ReadGroundTruthDepth(workspace, view.name);
    const MapCamera camera = MapCamera::FromView(view, depth.width(), depth.height());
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
