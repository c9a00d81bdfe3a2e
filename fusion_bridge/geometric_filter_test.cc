// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/geometric_filter.h"

#include "colmap_plugin/formats/testing/temp_dir.h"
#include "fusion_bridge/filter_record.h"
#include "fusion_bridge/testing/plane_scene.h"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace mvs {
namespace {

namespace fs = std::filesystem;

std::vector<PinholeCamera> SceneCameras(const SparseModel& model, int map_width, int map_height) {
  std::vector<PinholeCamera> cameras;
  for (const auto& [id, image] : model.images) {
    View view;
    const Camera& camera = model.cameras.at(image.camera_id);
    view.width = static_cast<int>(camera.width);
    view.height = static_cast<int>(camera.height);
    view.K = camera.K();
    view.R = image.R();
    view.t = image.tvec;
    cameras.push_back(view.ScaledTo(map_width, map_height));
  }
  return cameras;
}

// Whether the world point projects in front of `camera` and at least `margin` pixels inside its map.
bool SeesWithMargin(const PinholeCamera& camera, const Eigen::Vector3d& world, double margin) {
  const Eigen::Vector3d p = camera.ProjectWorld(world);
  return p.z() > 0 && p.x() >= margin && p.y() >= margin && p.x() <= camera.width - 1 - margin &&
         p.y() <= camera.height - 1 - margin;
}

class GeometricFilterSceneTest : public ::testing::TestWithParam<int> {};

// Three views of a plane, exact depth, outliers injected into the reference: every pixel that both sources see
// survives, every outlier and every pixel that fewer than two sources see is removed.
TEST_P(GeometricFilterSceneTest, KeepsConsistentPixelsAndRemovesOutliers) {
  const int map_scale = GetParam();  // 1: maps at image size, 2: half size (K scaled as fusion does)
  testing::PlaneSceneOptions scene;
  scene.num_views = 3;
  scene.baseline = 2.5;  // wide, so the borders of the reference are seen by one source only
  const SparseModel model = testing::MakePlaneSceneModel(scene);
  const int w = scene.width / map_scale, h = scene.height / map_scale;
  const std::vector<PinholeCamera> cameras = SceneCameras(model, w, h);
  std::vector<MatFile> depths;
  for (const PinholeCamera& camera : cameras) depths.push_back(testing::RenderPlaneDepth(camera, scene.plane));

  const size_t ref = 1;
  MatFile reference = depths[ref];
  std::mt19937 random(11);
  std::vector<std::pair<int, int>> outliers;
  for (int k = 0; k < 200; ++k) {
    const int r = static_cast<int>(random() % h), c = static_cast<int>(random() % w);
    reference.at(r, c) *= (k % 2 == 0) ? 1.04f : 0.95f;  // 4-5 % off: far beyond 1 % depth error
    outliers.emplace_back(r, c);
  }
  std::vector<CameraDepthMap> sources = {{&depths[0], cameras[0]}, {&depths[2], cameras[2]}};
  ConsistencyOptions options;
  options.max_relative_depth_error = 0.01;  // COLMAP's filter: 1 px, 1 %, 2 consistent views
  options.min_num_consistent = 2;
  size_t kept = 0;
  const MatFile filtered = FilterDepthMapGeometrically({&reference, cameras[ref]}, sources, options, &kept);

  for (const auto& [r, c] : outliers) EXPECT_EQ(filtered.at(r, c), 0.0f) << "outlier " << c << "," << r;
  size_t expected_kept = 0, seen_by_both = 0, seen_by_one = 0;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      if (reference.at(r, c) != depths[ref].at(r, c)) continue;  // an outlier
      const Eigen::Vector3d world = cameras[ref].BackprojectToWorld(c, r, depths[ref].at(r, c));
      const bool inside_both = SeesWithMargin(cameras[0], world, 1.0) && SeesWithMargin(cameras[2], world, 1.0);
      const bool outside_one = !SeesWithMargin(cameras[0], world, -1.0) || !SeesWithMargin(cameras[2], world, -1.0);
      if (inside_both) {
        ++seen_by_both;
        EXPECT_EQ(filtered.at(r, c), depths[ref].at(r, c)) << "consistent pixel " << c << "," << r << " removed";
      } else if (outside_one) {
        ++seen_by_one;
        EXPECT_EQ(filtered.at(r, c), 0.0f) << "pixel " << c << "," << r << " seen by one source kept";
      }
      if (filtered.at(r, c) > 0) ++expected_kept;
    }
  }
  EXPECT_EQ(kept, expected_kept);
  EXPECT_GT(seen_by_both, static_cast<size_t>(w * h / 4));  // the set-up covers both cases
  EXPECT_GT(seen_by_one, static_cast<size_t>(w * h / 20));

  // With one consistent view enough, the pixels seen by one source come back; outliers still go.
  options.min_num_consistent = 1;
  const MatFile lenient = FilterDepthMapGeometrically({&reference, cameras[ref]}, sources, options);
  size_t lenient_kept = 0;
  for (float d : lenient.data()) lenient_kept += d > 0;
  EXPECT_GT(lenient_kept, kept);
  for (const auto& [r, c] : outliers) EXPECT_EQ(lenient.at(r, c), 0.0f);
}

// Two candidates a pixel (the refined depth and the network's before it): the reference takes, per pixel, the one
// the sources agree with, and a source agrees through either of its candidates.
TEST(ChooseConsistentDepths, TakesTheCandidateTheSourcesAgreeWith) {
  testing::PlaneSceneOptions scene;
  scene.num_views = 3;
  const SparseModel model = testing::MakePlaneSceneModel(scene);
  const int w = scene.width, h = scene.height;
  const std::vector<PinholeCamera> cameras = SceneCameras(model, w, h);
  std::vector<MatFile> exact;
  for (const PinholeCamera& camera : cameras) exact.push_back(testing::RenderPlaneDepth(camera, scene.plane));
  const auto scaled = [](const MatFile& depth, float factor) {
    MatFile out = depth;
    for (float& d : out.data()) d *= factor;
    return out;
  };
  // Reference: the depth is right on the left half, its alternative on the right half (4-5 % off elsewhere).
  const size_t ref = 1;
  MatFile depth = exact[ref], alternative = exact[ref];
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) (c < w / 2 ? alternative : depth).at(r, c) *= (c < w / 2 ? 0.95f : 1.04f);
  }
  // Sources: their depths are all wrong, their alternatives right.
  const MatFile wrong0 = scaled(exact[0], 1.06f), wrong2 = scaled(exact[2], 0.94f);
  const std::vector<CameraDepthMap> sources = {{&wrong0, cameras[0], {&exact[0]}}, {&wrong2, cameras[2], {&exact[2]}}};
  ConsistencyOptions options;
  options.max_relative_depth_error = 0.01;
  size_t num_alternative = 0;
  const MatFile chosen =
      ChooseConsistentDepths({&depth, cameras[ref], {&alternative}}, sources, options, &num_alternative);
  size_t seen = 0, right_half_seen = 0;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const Eigen::Vector3d world = cameras[ref].BackprojectToWorld(c, r, exact[ref].at(r, c));
      if (!SeesWithMargin(cameras[0], world, 1.0) || !SeesWithMargin(cameras[2], world, 1.0)) continue;
      ++seen;
      right_half_seen += c >= w / 2;
      ASSERT_EQ(chosen.at(r, c), exact[ref].at(r, c)) << "pixel " << c << "," << r;
    }
  }
  EXPECT_GT(seen, static_cast<size_t>(w * h / 3));
  EXPECT_GE(num_alternative, right_half_seen);
  EXPECT_LE(num_alternative, static_cast<size_t>(w * h / 2) + h);

  // The filter keeps the chosen depths; without the sources' alternatives nothing agrees and all goes.
  size_t kept = 0;
  const MatFile filtered = FilterDepthMapGeometrically({&depth, cameras[ref], {&alternative}}, sources, options, &kept);
  EXPECT_GE(kept, seen);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      if (filtered.at(r, c) > 0) ASSERT_EQ(filtered.at(r, c), exact[ref].at(r, c)) << c << "," << r;
    }
  }
  const std::vector<CameraDepthMap> single = {{&wrong0, cameras[0]}, {&wrong2, cameras[2]}};
  FilterDepthMapGeometrically({&depth, cameras[ref], {&alternative}}, single, options, &kept);
  EXPECT_EQ(kept, 0u);

  // An alternative of another size is an error.
  const MatFile small(w / 2, h / 2, 1, 1.0f);
  EXPECT_THROW(ChooseConsistentDepths({&depth, cameras[ref], {&small}}, sources, options), std::runtime_error);

  // A third candidate (the plane sweep's): where neither the depth nor the first alternative is right, the
  // second is taken; a missing (null) alternative is passed over.
  MatFile third = scaled(exact[ref], 1.05f);
  for (int r = 0; r < h; ++r) {
    for (int c = w / 2; c < w; ++c) third.at(r, c) = exact[ref].at(r, c);
  }
  MatFile wrong_alternative = scaled(exact[ref], 0.95f);  // wrong everywhere now
  size_t num_third = 0;
  const MatFile chosen3 = ChooseConsistentDepths({&depth, cameras[ref], {nullptr, &wrong_alternative, &third}}, sources,
                                                 options, &num_third);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const Eigen::Vector3d world = cameras[ref].BackprojectToWorld(c, r, exact[ref].at(r, c));
      if (!SeesWithMargin(cameras[0], world, 1.0) || !SeesWithMargin(cameras[2], world, 1.0)) continue;
      // Left: only the depth itself is right; right: only the third candidate.
      ASSERT_EQ(chosen3.at(r, c), exact[ref].at(r, c)) << "pixel " << c << "," << r;
    }
  }
  EXPECT_GE(num_third, right_half_seen);
  EXPECT_LE(num_third, static_cast<size_t>(w * h / 2) + h);
}

INSTANTIATE_TEST_SUITE_P(MapScales, GeometricFilterSceneTest, ::testing::Values(1, 2));

// A view checked against many sources needs more of them to agree: one exact source of four keeps nothing when
// four sources call for two, and keeps its pixels when the view has only three sources.
TEST(FilterDepthMapGeometrically, ViewsWithManySourcesNeedMoreOfThemToAgree) {
  testing::PlaneSceneOptions scene;
  scene.num_views = 5;
  const SparseModel model = testing::MakePlaneSceneModel(scene);
  const std::vector<PinholeCamera> cameras = SceneCameras(model, scene.width, scene.height);
  std::vector<MatFile> exact, wrong;
  for (const PinholeCamera& camera : cameras) {
    exact.push_back(testing::RenderPlaneDepth(camera, scene.plane));
    wrong.push_back(exact.back());
    for (float& d : wrong.back().data()) d *= 1.1f;
  }
  const std::vector<CameraDepthMap> four = {
      {&exact[0], cameras[0]}, {&wrong[1], cameras[1]}, {&wrong[3], cameras[3]}, {&wrong[4], cameras[4]}};
  const std::vector<CameraDepthMap> three(four.begin(), four.end() - 1);
  ConsistencyOptions options;
  options.many_sources_min_num_consistent = 2;
  ASSERT_EQ(options.many_sources, 4);
  EXPECT_EQ(options.MinNumConsistent(3), 1);
  EXPECT_EQ(options.MinNumConsistent(4), 2);
  size_t kept = 0;
  FilterDepthMapGeometrically({&exact[2], cameras[2]}, four, options, &kept);
  EXPECT_EQ(kept, 0u);
  FilterDepthMapGeometrically({&exact[2], cameras[2]}, three, options, &kept);
  EXPECT_GT(kept, exact[2].data().size() / 3);
  options.many_sources_min_num_consistent = 1;
  FilterDepthMapGeometrically({&exact[2], cameras[2]}, four, options, &kept);
  EXPECT_GT(kept, exact[2].data().size() / 3);
  options.many_sources = 0;
  EXPECT_THROW(options.Check(), std::runtime_error);
}

// A view with further candidate depths is checked within candidates_max_relative_depth_error (0.4 %), one with
// none within max_relative_depth_error (1 %): a source 0.7 % off confirms only the second.
TEST(FilterDepthMapGeometrically, ViewsWithCandidatesAreCheckedMoreTightly) {
  testing::PlaneSceneOptions scene;
  scene.num_views = 2;
  const SparseModel model = testing::MakePlaneSceneModel(scene);
  const std::vector<PinholeCamera> cameras = SceneCameras(model, scene.width, scene.height);
  const MatFile reference = testing::RenderPlaneDepth(cameras[0], scene.plane);
  MatFile source = testing::RenderPlaneDepth(cameras[1], scene.plane);
  for (float& d : source.data()) d *= 1.007f;
  const MatFile no_depth(reference.width(), reference.height(), 1);  // a candidate map without a depth
  ConsistencyOptions options;
  ASSERT_EQ(options.max_relative_depth_error, 0.01);
  ASSERT_EQ(options.candidates_max_relative_depth_error, 0.004);
  EXPECT_EQ(options.MaxRelativeDepthError(false), 0.01);
  EXPECT_EQ(options.MaxRelativeDepthError(true), 0.004);
  size_t alone = 0, with_candidate = 0;
  FilterDepthMapGeometrically({&reference, cameras[0]}, {{&source, cameras[1]}}, options, &alone);
  FilterDepthMapGeometrically({&reference, cameras[0], {&no_depth}}, {{&source, cameras[1]}}, options, &with_candidate);
  EXPECT_GT(alone, reference.data().size() / 3);
  EXPECT_EQ(with_candidate, 0u);
  options.candidates_max_relative_depth_error = 0.01;
  FilterDepthMapGeometrically({&reference, cameras[0], {&no_depth}}, {{&source, cameras[1]}}, options, &with_candidate);
  EXPECT_EQ(with_candidate, alone);
  options.candidates_max_relative_depth_error = 0;
  EXPECT_THROW(options.Check(), std::runtime_error);
}

TEST(ConsistencyOptions, RejectsBadValues) {
  ConsistencyOptions options;
  options.max_reprojection_error = 0;
  EXPECT_THROW(options.Check(), std::runtime_error);
  options = ConsistencyOptions();
  options.min_num_consistent = -1;
  EXPECT_THROW(options.Check(), std::runtime_error);
  GeometricFilterOptions filter;
  filter.output_type = "photometric";
  EXPECT_THROW(filter.Check(), std::runtime_error);
}

// The workspace version: reads photometric maps (at half the image size), applies the confidence filter,
// computes missing normals, writes geometric depth and normal maps beside them.
// Four views of the plane scene with 80x60 maps, written under `path`.
Workspace FourViewPlaneWorkspace(const std::string& path) {
  testing::PlaneSceneOptions scene;
  scene.num_views = 4;
  scene.map_width = 80;
  scene.map_height = 60;
  testing::WritePlaneWorkspace(path, scene);
  return Workspace(path);
}

TEST(GeometricFilter, WritesGeometricMapsIntoTheWorkspace) {
  TempDir dir;
  const Workspace workspace = FourViewPlaneWorkspace(dir.path());

  // Outliers in view_1, and a low-confidence block in view_2.
  const std::string depth1 = workspace.DepthMapPath("view_1.png", "photometric");
  MatFile view1 = ReadMatFile(depth1);
  for (int c = 10; c < 20; ++c) view1.at(30, c) *= 1.1f;
  WriteMatFile(depth1, view1);
  MatFile confidence(80, 60, 1, 0.9f);
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 10; ++c) confidence.at(r + 25, c + 35) = 0.05f;
  }
  WriteMatFile(workspace.ConfidenceMapPath("view_2.png"), confidence);

  GeometricFilterOptions options;
  options.verbose = false;
  options.use_photometric_filter = true;  // off by default; here its confidence maps are under test
  const GeometricFilterResult result = GeometricFilter(workspace, options);
  ASSERT_EQ(result.views.size(), 4u);
  for (const GeometricFilterViewResult& view : result.views) {
    EXPECT_EQ(view.num_sources, 3u) << view.name;
    EXPECT_GT(view.num_kept, view.num_input / 3) << view.name;
    EXPECT_LE(view.num_kept, view.num_after_photometric) << view.name;
    const MatFile depth = ReadMatFile(workspace.DepthMapPath(view.name, "geometric"), 1);
    const MatFile normals = ReadMatFile(workspace.NormalMapPath(view.name, "geometric"), 3);
    EXPECT_TRUE(fs::exists(workspace.NormalMapPath(view.name, "photometric"))) << view.name;
    ASSERT_EQ(depth.width(), 80);
    for (int r = 0; r < 60; ++r) {
      for (int c = 0; c < 80; ++c) {
        const float n = std::abs(normals.at(r, c, 0)) + std::abs(normals.at(r, c, 1)) + std::abs(normals.at(r, c, 2));
        if (depth.at(r, c) > 0) {
          EXPECT_GT(n, 0.5f);
        } else {
          EXPECT_EQ(n, 0.0f);
        }
      }
    }
  }
  const MatFile filtered1 = ReadMatFile(workspace.DepthMapPath("view_1.png", "geometric"));
  for (int c = 10; c < 20; ++c) EXPECT_EQ(filtered1.at(30, c), 0.0f);
  const MatFile filtered2 = ReadMatFile(workspace.DepthMapPath("view_2.png", "geometric"));
  EXPECT_EQ(filtered2.at(30, 40), 0.0f);  // low confidence
  EXPECT_GT(result.views[2].num_input, result.views[2].num_after_photometric + 99);
  EXPECT_EQ(CountTemporaryFiles(dir.path()), 0);

  // Existing normal maps are kept; recompute_normals replaces them (here after a new, fronto-parallel depth).
  const std::string normal3 = workspace.NormalMapPath("view_3.png", "photometric");
  const MatFile old_normals = ReadMatFile(normal3);
  EXPECT_GT(std::abs(old_normals.at(30, 40, 2) + 1.0f), 1e-3);  // the tilted plane's normal
  const MatFile true3 = ReadMatFile(workspace.DepthMapPath("view_3.png", "photometric"));
  WriteMatFile(workspace.DepthMapPath("view_3.png", "photometric"), MatFile(80, 60, 1, 5.0f));
  options.image_names = {"view_3.png"};
  options.use_photometric_filter = false;
  GeometricFilter(workspace, options);
  EXPECT_EQ(ReadMatFile(normal3).data(), old_normals.data());
  options.recompute_normals = true;
  GeometricFilter(workspace, options);
  EXPECT_NEAR(ReadMatFile(normal3).at(30, 40, 2), -1.0f, 1e-5);
  options.recompute_normals = false;

  // Alternative maps (the network's before the refinement): where a view's depth is off and its alternative is
  // right, the geometric map takes the alternative, with normals of the chosen depths.
  // view 3's photometric depth is the flat map written above, which no source agrees with.
  WriteMatFile(workspace.DepthMapPath("view_3.png", "unrefined"), true3);
  options.alternative_types = {"unrefined", "sweep"};  // no sweep maps: the unrefined candidates alone
  const GeometricFilterResult chosen = GeometricFilter(workspace, options);
  ASSERT_EQ(chosen.views.size(), 1u);
  EXPECT_GT(chosen.views[0].num_alternative, chosen.views[0].num_kept / 2);
  const MatFile chosen3 = ReadMatFile(workspace.DepthMapPath("view_3.png", "geometric"));
  const MatFile chosen_normals3 = ReadMatFile(workspace.NormalMapPath("view_3.png", "geometric"));
  EXPECT_EQ(chosen3.at(30, 40), true3.at(30, 40));
  EXPECT_GT(std::abs(chosen_normals3.at(30, 40, 2) + 1.0f), 1e-3);  // the plane's normal, not the flat map's
  ASSERT_EQ(chosen.views[0].num_from_alternatives.size(), 2u);
  EXPECT_EQ(chosen.views[0].num_from_alternatives[0], chosen.views[0].num_alternative);
  EXPECT_EQ(chosen.views[0].num_from_alternatives[1], 0u);

  // A second alternative: taken where it alone is right.
  MatFile off3 = true3;
  for (float& d : off3.data()) d *= 1.06f;
  MatFile near3 = true3;
  for (float& d : near3.data()) d *= 1.001f;
  WriteMatFile(workspace.DepthMapPath("view_3.png", "unrefined"), off3);
  WriteMatFile(workspace.DepthMapPath("view_3.png", "sweep"), true3);
  const GeometricFilterResult from_sweep = GeometricFilter(workspace, options);
  EXPECT_GT(from_sweep.views[0].num_from_alternatives[1], from_sweep.views[0].num_kept / 2);
  EXPECT_EQ(from_sweep.views[0].num_from_alternatives[0], 0u);
  EXPECT_EQ(ReadMatFile(workspace.DepthMapPath("view_3.png", "geometric")).at(30, 40), true3.at(30, 40));
  // Both within the limits of every source (0.1 % apart): the one the sources disagree with least, the exact one,
  // or without that tie-break the earlier one.
  WriteMatFile(workspace.DepthMapPath("view_3.png", "unrefined"), near3);
  WriteMatFile(workspace.DepthMapPath("view_3.png", "sweep"), true3);
  const GeometricFilterResult tie = GeometricFilter(workspace, options);
  EXPECT_GT(tie.views[0].num_from_alternatives[1], tie.views[0].num_kept * 9 / 10);
  options.consistency.break_ties_by_disagreement = false;
  const GeometricFilterResult earliest = GeometricFilter(workspace, options);
  EXPECT_GT(earliest.views[0].num_from_alternatives[0], earliest.views[0].num_kept * 9 / 10);
  EXPECT_LT(earliest.views[0].num_from_alternatives[1], earliest.views[0].num_kept / 100);  // where only it agrees
  options.consistency.break_ties_by_disagreement = true;
  fs::remove(workspace.DepthMapPath("view_3.png", "sweep"));

  options.alternative_types = {"photometric"};
  EXPECT_THROW(GeometricFilter(workspace, options), std::runtime_error);
  // A misspelt candidate type selects no map: refused, naming it.
  for (const char* misspelt : {"swep_2", "sweep1", "sweep_", "sweep_01", "Unrefined"}) {
    options.alternative_types = {"sweep", misspelt};
    try {
      GeometricFilter(workspace, options);
      ADD_FAILURE() << misspelt << ": no error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + misspelt + "' names no candidate map"), std::string::npos)
          << e.what();
    }
  }
  options.alternative_types = {"unrefined", "unrefined"};
  EXPECT_THROW(GeometricFilter(workspace, options), std::runtime_error);
  WriteMatFile(workspace.DepthMapPath("view_3.png", "unrefined"), MatFile(40, 30, 1, 1.0f));
  options.alternative_types = {"unrefined"};
  try {
    GeometricFilter(workspace, options);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("view_3.png.unrefined.bin"), std::string::npos) << e.what();
  }
  fs::remove(workspace.DepthMapPath("view_3.png", "unrefined"));
  options.alternative_types.clear();

  // A restricted run touches only the named view; a missing map is an error naming its file.
  options.image_names = {"view_3.png"};
  EXPECT_EQ(GeometricFilter(workspace, options).views.size(), 1u);
  fs::remove(workspace.DepthMapPath("view_0.png", "photometric"));
  options.image_names = {"view_0.png"};
  try {
    GeometricFilter(workspace, options);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("view_0.png.photometric.bin"), std::string::npos) << e.what();
  }
}

// The filter records its options beside its maps; a later check with other options, or for a view it did not
// filter, names what differs, so that maps made with other options are not taken as up to date.
// A disk that fills while the filter writes must not leave a view with a new geometric depth map beside an old
// normal map (the normals would be masked by other depths). A file-size limit in a child process fails every
// write of a normal map (3 channels) while a depth map (1 channel) still fits.
TEST(GeometricFilter, AFailedWriteLeavesNoDepthMapBesideOtherNormals) {
  TempDir dir;
  const Workspace workspace = FourViewPlaneWorkspace(dir.path());
  const std::string outlier_path = workspace.DepthMapPath("view_1.png", "photometric");
  MatFile outliers = ReadMatFile(outlier_path);
  for (int c = 0; c < 80; c += 2) outliers.at(30, c) *= 1.2f;
  WriteMatFile(outlier_path, outliers);
  GeometricFilterOptions options;
  options.verbose = false;
  options.num_threads = 1;
  GeometricFilter(workspace, options);  // the maps a re-filter replaces
  options.consistency.min_num_consistent = 3;
  options.consistency.many_sources_min_num_consistent = 3;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);         // a write past the limit fails with EFBIG instead of killing the process
    const rlim_t bytes = 80 * 60 * 4 * 2;  // a depth map fits, a normal map does not
    const rlimit limit{bytes, bytes};
    setrlimit(RLIMIT_FSIZE, &limit);
    try {
      GeometricFilter(workspace, options);
    } catch (const std::exception&) {
      _exit(3);
    }
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3) << "the failed write is an error";
  for (const View& view : workspace.views()) {
    const std::string depth_path = workspace.DepthMapPath(view.name, "geometric");
    if (!fs::exists(depth_path)) continue;
    const MatFile depth = ReadMatFile(depth_path, 1);
    const MatFile normals = ReadMatFile(workspace.NormalMapPath(view.name, "geometric"), 3);
    size_t mismatched = 0;
    for (int r = 0; r < depth.height(); ++r) {
      for (int c = 0; c < depth.width(); ++c) {
        const bool has_normal = normals.at(r, c, 0) != 0 || normals.at(r, c, 1) != 0 || normals.at(r, c, 2) != 0;
        mismatched += (depth.at(r, c) > 0) != has_normal;
      }
    }
    EXPECT_EQ(mismatched, 0u) << view.name << ": its depth and normal maps come from different runs";
  }
}

TEST(GeometricFilter, RecordsTheOptionsThatMadeItsMaps) {
  TempDir dir;
  testing::PlaneSceneOptions scene;
  scene.num_views = 3;
  testing::WritePlaneWorkspace(dir.path(), scene);
  const Workspace workspace(dir.path());
  GeometricFilterOptions options;
  options.verbose = false;
  options.consistency.min_num_consistent = 2;
  const std::vector<std::string> names = {"view_0.png", "view_1.png", "view_2.png"};
  EXPECT_NE(FilterRecordMismatch(workspace, options, names).find("missing"), std::string::npos);
  GeometricFilter(workspace, options);
  EXPECT_EQ(FilterRecordMismatch(workspace, options, names), "");
  {
    // An input map replaced by another with an older file time (a copy, a restore): its content decides.
    const std::string depth_path = workspace.DepthMapPath("view_0.png", options.input_type);
    const auto time = fs::last_write_time(depth_path);
    MatFile depth = ReadMatFile(depth_path, 1);
    for (float& d : depth.data()) d *= 1.01f;
    const std::string original = ReadFileContents(depth_path);
    WriteMatFile(depth_path, depth);
    fs::last_write_time(depth_path, time - std::chrono::hours(24));
    EXPECT_EQ(FilterRecordMismatch(workspace, options, names),
              "view_0.png's input maps changed since they were filtered");
    std::ofstream(depth_path, std::ios::binary) << original;  // the same bytes again: up to date
    EXPECT_EQ(FilterRecordMismatch(workspace, options, names), "");
    // A record without the inputs' digests (an older version's) is not up to date.
    const std::string record_path = FilterRecordPath(workspace, options.output_type);
    const std::string record = ReadFileContents(record_path);
    std::string without_inputs;
    std::istringstream lines(record);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind("input=", 0) != 0) without_inputs += line + "\n";
    std::ofstream(record_path, std::ios::binary) << without_inputs;
    EXPECT_NE(FilterRecordMismatch(workspace, options, names).find("input maps changed"), std::string::npos);
    std::ofstream(record_path, std::ios::binary) << record;
  }
  GeometricFilterOptions defaults;
  const std::string other = FilterRecordMismatch(workspace, defaults, names);
  EXPECT_NE(other.find("min_num_consistent 2 -> 1"), std::string::npos) << other;
  EXPECT_EQ(other.find("many_sources="), std::string::npos) << other;  // only what differs
  defaults.consistency.min_num_consistent = 2;
  defaults.alternative_types = {"sweep"};
  EXPECT_NE(FilterRecordMismatch(workspace, defaults, names).find("alternative_types"), std::string::npos);
  options.image_names = {"view_1.png"};
  GeometricFilter(workspace, options);
  EXPECT_NE(FilterRecordMismatch(workspace, options, names).find("view_0.png was not filtered"), std::string::npos);
}

// The filter's default candidates are the names the stereo writes: the unrefined map and every default sweep.
TEST(GeometricFilterCandidates, OneListOfNames) {
  EXPECT_EQ(GeometricFilterOptions().alternative_types,
            (std::vector<std::string>{"unrefined", "sweep", "sweep_1", "sweep_2"}));
  for (size_t k = 0; k < 12; ++k) EXPECT_TRUE(IsCandidateMapKind(SweepMapKind(k))) << k;
  EXPECT_TRUE(IsCandidateMapKind(kUnrefinedMapKind));
  for (const char* other : {"photometric", "geometric", "sweep_x", "sweep_-1", "", "sweep_1 "}) {
    EXPECT_FALSE(IsCandidateMapKind(other)) << other;
  }
}

// A kind a method registers joins the filter's default list: where a view's photometric depth is off and the
// registered map is right, the filtered map takes it; once unregistered, the default list is the built-in one again.
TEST(GeometricFilterCandidates, ARegisteredKindIsReadByTheDefaultFilter) {
  TempDir dir;
  const Workspace workspace = FourViewPlaneWorkspace(dir.path());
  const std::string photometric = workspace.DepthMapPath("view_3.png", "photometric");
  const MatFile truth = ReadMatFile(photometric);
  MatFile off = truth;
  for (float& d : off.data()) d *= 1.08f;
  WriteMatFile(photometric, off);
  WriteMatFile(workspace.DepthMapPath("view_3.png", "test_method_depth"), truth);
  {
    const CandidateMapKindRegistration registration("test_method_depth");
    EXPECT_TRUE(IsCandidateMapKind("test_method_depth"));
    GeometricFilterOptions options;
    options.verbose = false;
    options.image_names = {"view_3.png"};
    ASSERT_EQ(options.alternative_types.back(), "test_method_depth");
    const GeometricFilterResult result = GeometricFilter(workspace, options);
    ASSERT_EQ(result.views.size(), 1u);
    EXPECT_GT(result.views[0].num_from_alternatives.back(), result.views[0].num_input / 2);
    EXPECT_EQ(ReadMatFile(workspace.DepthMapPath("view_3.png", "geometric")).at(30, 40), truth.at(30, 40));
    EXPECT_THROW(CandidateMapKindRegistration("test_method_depth"), std::invalid_argument);
  }
  EXPECT_FALSE(IsCandidateMapKind("test_method_depth"));
  EXPECT_EQ(GeometricFilterOptions().alternative_types, CandidateMapKinds(kDefaultNumSweepCandidates));
  EXPECT_EQ(GeometricFilterOptions().alternative_types.size(), 1 + kDefaultNumSweepCandidates);
  for (const char* bad : {"photometric", "geometric", "sweep_2", "Capital", "with space", ""}) {
    EXPECT_THROW(CandidateMapKindRegistration{bad}, std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace mvs
