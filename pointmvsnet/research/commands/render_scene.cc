// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet_research render_scene: a synthetic multi-view scene with exact ground truth, written as a folder
// (images/, sparse/ with the exact PINHOLE cameras, gt/ with depth and normal maps, mesh and scene info).
#include "colmap_plugin/commands/command.h"
#include "pointmvsnet/synthetic/scene_folder.h"
#include "pointmvsnet/synthetic/scene_generator.h"

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "render a synthetic textured scene with exact ground-truth depth, normals, mesh and cameras (COLMAP model)";

// Defaults as people write them ("0.15", not "0.14999999999999999").
std::string Text(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

int RunRenderScene(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string output_path;
  SceneOptions scene;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("output_path", po::value<std::string>(&output_path)->required(), "folder to write (created if needed)")
      ("Scene.kind", po::value<std::string>(&scene.kind)->default_value(scene.kind),
       "object_ring | room | facade | terrain")
      ("Scene.seed", po::value<uint64_t>(&scene.seed)->default_value(scene.seed), "random seed (same seed -> same bytes)")
      ("Scene.num_views", po::value<int>(&scene.num_views)->default_value(scene.num_views), "number of cameras")
      ("Scene.width", po::value<int>(&scene.width)->default_value(scene.width), "image width")
      ("Scene.height", po::value<int>(&scene.height)->default_value(scene.height), "image height")
      ("Scene.fov_deg", po::value<double>(&scene.fov_deg)->default_value(scene.fov_deg, Text(scene.fov_deg)), "horizontal field of view")
      ("Scene.trajectory", po::value<std::string>(&scene.trajectory)->default_value(scene.trajectory),
       "auto | ring | hemisphere | free (ring and hemisphere: object_ring only)")
      ("Scene.ring_arc_deg", po::value<double>(&scene.ring_arc_deg)->default_value(scene.ring_arc_deg, Text(scene.ring_arc_deg)),
       "azimuth span of a ring, degrees")
      ("Scene.supersampling", po::value<int>(&scene.supersampling)->default_value(scene.supersampling),
       "s x s colour samples a pixel (anti-aliasing)")
      ("Scene.texture_split", po::value<std::string>(&scene.texture_split)->default_value(scene.texture_split),
       "photos to texture with: train | validation | test | all")
      ("Scene.texture_dirs", po::value<std::string>(&scene.texture_dirs)->default_value(scene.texture_dirs, "\"\""),
       "comma-separated photo folders (empty = the Debian packages' folders)")
      ("Scene.max_texture_size", po::value<int>(&scene.max_texture_size)->default_value(scene.max_texture_size),
       "longer side of a texture, pixels")
      ("Scene.num_textures", po::value<int>(&scene.num_textures)->default_value(scene.num_textures),
       "photos used in one scene")
      ("Scene.exposure_variation",
       po::value<double>(&scene.exposure_variation)->default_value(scene.exposure_variation, Text(scene.exposure_variation)),
       "per-view gain in [1 - v, 1 + v]")
      ("Scene.specular", po::value<double>(&scene.specular)->default_value(scene.specular, Text(scene.specular)),
       "specular highlight strength (0 = Lambertian)")
      ("Scene.noise_sigma", po::value<double>(&scene.noise_sigma)->default_value(scene.noise_sigma, Text(scene.noise_sigma)),
       "Gaussian image noise, 8-bit units")
      ("Scene.blur_sigma", po::value<double>(&scene.blur_sigma)->default_value(scene.blur_sigma, Text(scene.blur_sigma)),
       "Gaussian image blur, pixels");
  // clang-format on
  if (!ParseCommandOptions("render_scene", kSummary, options, argc, argv)) return 0;
  if (output_path.empty()) throw std::runtime_error("render_scene: --output_path is empty");
  scene.Check();

  const auto start = std::chrono::steady_clock::now();
  std::printf("Generating %s scene (seed %llu, %d views, %dx%d)\n", scene.kind.c_str(),
              static_cast<unsigned long long>(scene.seed), scene.num_views, scene.width, scene.height);
  const Scene generated = GenerateScene(scene);
  std::printf("  %zu triangles, %zu textures:", generated.mesh.NumFaces(), generated.textures.size());
  for (const auto& texture : generated.textures) std::printf(" %s", texture->name.c_str());
  std::printf("\n");
  std::fflush(stdout);
  const SceneFolderSummary summary =
      WriteSceneFolder(generated, output_path, [](int index, int count, const SceneCamera& camera, double seconds) {
        std::printf("Rendering view %d / %d for %s in %.3fs\n", index + 1, count, camera.name.c_str(), seconds);
        std::fflush(stdout);
      });
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("Depth range [%.6g, %.6g]; wrote %s\n", summary.depth_min, summary.depth_max, output_path.c_str());
  std::printf("Elapsed time: %.3f [minutes]\n", elapsed / 60.0);
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("render_scene", RunRenderScene, kSummary);

}  // namespace mvs
