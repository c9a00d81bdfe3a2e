// SPDX-License-Identifier: BSD-3-Clause
// Developer tool (not installed): renders a scene folder without the full colmap_pointmvsnet executable.
// Usage: synthetic_render_tool OUTPUT_DIR [kind] [seed] [num_views] [width] [height] [trajectory]
#include "pointmvsnet/synthetic/scene_folder.h"
#include "pointmvsnet/synthetic/scene_generator.h"

#include "pointmvsnet/synthetic/renderer.h"

#include <opencv2/core/utility.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUTPUT_DIR [kind] [seed] [num_views] [width] [height] [trajectory]\n", argv[0]);
    return 1;
  }
  try {
    mvs::SceneOptions options;
    if (argc > 2) options.kind = argv[2];
    if (argc > 3) options.seed = std::stoull(argv[3]);
    if (argc > 4) options.num_views = std::stoi(argv[4]);
    if (argc > 5) options.width = std::stoi(argv[5]);
    if (argc > 6) options.height = std::stoi(argv[6]);
    if (argc > 7) options.trajectory = argv[7];
    const auto start = std::chrono::steady_clock::now();
    const mvs::Scene scene = mvs::GenerateScene(options);
    const double generate = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("generated %s: %zu triangles, %zu textures in %.3f s\n", options.kind.c_str(), scene.mesh.NumFaces(),
                scene.textures.size(), generate);
    if (std::getenv("SYNTHETIC_BENCH")) {
      // Single-threaded timings of the passes on the first views.
      cv::setNumThreads(1);
      for (int pass = 0; pass < 3; ++pass) {
        mvs::RenderOptions render = mvs::RenderOptions::FromScene(options);
        render.render_image = pass != 1;
        render.render_depth = pass != 2;
        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        const int views = static_cast<int>(scene.cameras.size());
        for (int i = 0; i < views; ++i) mvs::RenderView(scene, scene.cameras[i], render);
        const double ms = 1000 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / views;
        const double cpu_ms = 1000.0 * (std::clock() - c0) / CLOCKS_PER_SEC / views;
        std::printf("1 thread, %s: %.1f ms wall, %.1f ms CPU a view\n",
                    pass == 0   ? "image + depth"
                    : pass == 1 ? "depth only"
                                : "image only",
                    ms, cpu_ms);
      }
      return 0;
    }
    const auto summary =
        mvs::WriteSceneFolder(scene, argv[1], [](int i, int n, const mvs::SceneCamera& camera, double s) {
          std::printf("view %d / %d %s: %.1f ms\n", i + 1, n, camera.name.c_str(), 1000 * s);
        });
    std::printf("depth range [%g, %g], render %.3f s\n", summary.depth_min, summary.depth_max, summary.render_seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 1;
  }
  return 0;
}
