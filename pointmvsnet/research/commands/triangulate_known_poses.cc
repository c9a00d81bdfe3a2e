// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet_research triangulate_known_poses: its options, then TriangulateKnownPoses
// (pointmvsnet/research/known_pose_sfm.h).
#include "colmap_plugin/commands/command.h"
#include "pointmvsnet/research/known_pose_sfm.h"

#include <string>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "COLMAP SfM on a scene with known cameras (SIFT on CPU, exhaustive matching, point_triangulator on the fixed "
    "poses, image_undistorter): a dense workspace with the scene's gt/";

int RunTriangulateKnownPoses(int argc, char** argv) {
  namespace po = boost::program_options;
  KnownPoseSfmOptions o;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("scene_path", po::value<std::string>(&o.scene_path)->required(),
       "the scene: images/ and sparse/{cameras,images}.txt with one PINHOLE camera and the known poses")
      ("output_path", po::value<std::string>(&o.output_path)->required(),
       "the dense workspace to write (sfm/ inside keeps COLMAP's database, models and logs)")
      ("colmap_path", po::value<std::string>(&o.colmap_path)->default_value(o.colmap_path), "COLMAP's executable")
      ("sqlite_path", po::value<std::string>(&o.sqlite_path)->default_value(o.sqlite_path),
       "sqlite3's executable (reads the image ids COLMAP's database gave)")
      ("num_threads", po::value<int>(&o.num_threads)->default_value(o.num_threads), "COLMAP's threads (-1: all cores)")
      ("SiftExtraction.max_num_features",
       po::value<int>(&o.sift_max_num_features)->default_value(o.sift_max_num_features),
       "SIFT features an image (fewer makes exhaustive matching much faster)");
  // clang-format on
  if (!ParseCommandOptions("triangulate_known_poses", kSummary, options, argc, argv)) return 0;
  TriangulateKnownPoses(o);
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("triangulate_known_poses", RunTriangulateKnownPoses, kSummary);

}  // namespace mvs
