// SPDX-License-Identifier: BSD-3-Clause
// The patch_match_stereo command on small synthetic workspaces: COLMAP's file layout, resume after a kill
// with identical maps, shards, and every bad input a user meets, each with a clear error and nothing
// corrupt left behind. Random (seeded) weights: these tests check the job, not the network's accuracy.
#include "colmap_plugin/formats/map_record.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/testing/lock_holder.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "colmap_plugin/formats/workspace.h"
#include "colmap_plugin/stereo/stereo_runner.h"
#include "fusion_bridge/filter_record.h"
#include "pointmvsnet/depth_estimator.h"
#include "tests/e2e/e2e_support.h"
#include "tests/e2e/stereo_command_fixture.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

namespace mvs {
namespace {

namespace fs = std::filesystem;

TEST_F(StereoCommand, WritesColmapMapsForEveryView) {
  const std::string workspace_path = CopyWorkspace("full");
  const StereoReport report = RunStereo(SmallStereo(workspace_path, weights_));
  ASSERT_EQ(report.Count(StereoViewReport::Status::kDone), 5u);
  EXPECT_TRUE(report.geometric_filter_ran);
  const Workspace workspace(workspace_path);
  for (const View& view : workspace.views()) {
    const MatFile depth = ReadMatFile(workspace.DepthMapPath(view.name, "photometric"), 1);
    // Two iterations end at 1/4 of the image; the maps are written at the image's size.
    EXPECT_EQ(depth.width(), view.width);
    EXPECT_EQ(depth.height(), view.height);
    EXPECT_EQ(ReadMatFile(workspace.NormalMapPath(view.name, "photometric"), 3).width(), depth.width());
    EXPECT_EQ(ReadMatFile(workspace.ConfidenceMapPath(view.name), 2).width(), depth.width());
    EXPECT_TRUE(fs::exists(workspace.DepthMapPath(view.name, "geometric")));
    EXPECT_TRUE(fs::exists(workspace.NormalMapPath(view.name, "geometric")));
  }
  EXPECT_EQ(ReadFusionConfig(workspace.FusionConfigPath()).size(), 5u);
  EXPECT_EQ(CountTemporaryFiles(workspace_path), 0);
  // A second run skips every view and changes nothing.
  const auto before = MapBytes(workspace_path);
  const StereoReport again = RunStereo(SmallStereo(workspace_path, weights_));
  EXPECT_EQ(again.Count(StereoViewReport::Status::kSkipped), 5u);
  EXPECT_EQ(MapBytes(workspace_path), before);

  // Without upsampling the maps keep the last iteration's resolution.
  const std::string native_path = CopyWorkspace("native_size");
  StereoOptions native = SmallStereo(native_path, weights_);
  native.upsample_maps = false;
  RunStereo(native);
  const Workspace native_workspace(native_path);
  const View& first = native_workspace.view(0);
  EXPECT_EQ(ReadMatFile(native_workspace.DepthMapPath(first.name, "photometric"), 1).width(), first.width / 4);
  EXPECT_EQ(ReadMatFile(native_workspace.ConfidenceMapPath(first.name), 2).height(), first.height / 4);
}

TEST_F(StereoCommand, PlaneSweepMethodNeedsNoWeightsAndMeasuresTheScene) {
  // Five views over 60 degrees of the ring: baselines a fronto-parallel sweep can match (the template's
  // 72 degrees between views are not).
  SyntheticWorkspaceOptions narrow;
  narrow.ring_arc_deg = 60;
  narrow.width = 160;
  narrow.height = 120;
  const std::string workspace_path = MakeSyntheticWorkspace(*root_ / "plane_sweep", narrow);
  std::string log;
  const int status = RunShell(kBinary + " patch_match_stereo --workspace_path " + workspace_path +
                                  " --PatchMatchStereo.method plane_sweep --PointMVSNet.num_depth_planes 96"
                                  " --PointMVSNet.weights_path " +
                                  workspace_path + "/no_such.weights",
                              &log);
  ASSERT_EQ(status, 0) << log;
  EXPECT_NE(log.find("plane-sweep NCC"), std::string::npos) << log;
  EXPECT_EQ(log.find("of the depths moved"), std::string::npos) << "the photometric refinement is the network's";
  const Workspace workspace(workspace_path);
  std::vector<double> errors;
  size_t pixels = 0;
  for (const View& view : workspace.views()) {
    const MatFile depth = ReadMatFile(workspace.DepthMapPath(view.name, "photometric"), 1);
    EXPECT_EQ(depth.width(), view.width);  // the sweep keeps the processing size
    EXPECT_EQ(depth.height(), view.height);
    EXPECT_TRUE(fs::exists(workspace.DepthMapPath(view.name, "geometric")));
    const MatFile truth = ReadGroundTruthDepth(workspace, view.name);
    for (int r = 0; r < depth.height(); ++r)
      for (int c = 0; c < depth.width(); ++c) {
        const float gt = truth.at(r, c);
        if (gt <= 0) continue;
        ++pixels;
        if (depth.at(r, c) > 0) errors.push_back(std::abs(depth.at(r, c) - gt) / gt);
      }
  }
  ASSERT_GT(errors.size(), pixels / 2) << "the sweep should keep most textured pixels";
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.03);  // measured 0.021 with 64 planes; wrong depths give 0.3-0.5
  // A method that does not exist is an option error.
  EXPECT_EQ(RunShell(kBinary + " patch_match_stereo --workspace_path " + workspace_path +
                         " --PatchMatchStereo.method patch_match",
                     &log),
            1);
  EXPECT_NE(log.find("--PatchMatchStereo.method"), std::string::npos) << log;
  // So is a step schedule that does not fit the iterations.
  EXPECT_EQ(RunShell(kBinary + " patch_match_stereo --workspace_path " + workspace_path +
                         " --PointMVSNet.num_iterations 2 --PointMVSNet.flow_step_fractions 1,0.75,0.15",
                     &log),
            1);
  EXPECT_NE(log.find("3 steps for --PointMVSNet.num_iterations 2"), std::string::npos) << log;
  EXPECT_EQ(RunShell(kBinary + " patch_match_stereo --workspace_path " + workspace_path +
                         " --PointMVSNet.coarse_max_image_size 32",
                     &log),
            1);
  EXPECT_NE(log.find("--PointMVSNet.coarse_max_image_size must be -1 or >= 64"), std::string::npos) << log;
  EXPECT_EQ(RunShell(kBinary + " patch_match_stereo --workspace_path " + workspace_path +
                         " --PhotometricRefinement.search_range 0.7",
                     &log),
            1);
  EXPECT_NE(log.find("--PhotometricRefinement.search_range must be in (0, 0.5)"), std::string::npos) << log;
}

TEST_F(StereoCommand, PhotometricRefinementMovesTheNetworksDepths) {
  const std::string refined_path = CopyWorkspace("refined"), plain_path = CopyWorkspace("unrefined");
  StereoOptions refined = SmallStereo(refined_path, weights_), plain = SmallStereo(plain_path, weights_);
  ASSERT_TRUE(refined.refinement.Enabled());  // the default
  ASSERT_FALSE(refined.keep_unrefined);       // the default, beside the sweep's candidate
  refined.keep_unrefined = true;
  plain.refinement.rounds = 0;
  ASSERT_EQ(RunStereo(refined).Count(StereoViewReport::Status::kDone), 5u);
  ASSERT_EQ(RunStereo(plain).Count(StereoViewReport::Status::kDone), 5u);
  const Workspace a(refined_path), b(plain_path);
  size_t moved = 0, dropped = 0, pixels = 0;
  for (const View& view : a.views()) {
    const MatFile x = ReadMatFile(a.DepthMapPath(view.name, "photometric"), 1);
    const MatFile y = ReadMatFile(b.DepthMapPath(view.name, "photometric"), 1);
    ASSERT_EQ(x.width(), y.width());
    for (size_t i = 0; i < x.data().size(); ++i) {
      EXPECT_TRUE(!(x.data()[i] > 0) || y.data()[i] > 0) << "the refinement adds no depth";
      pixels += y.data()[i] > 0;
      dropped += y.data()[i] > 0 && !(x.data()[i] > 0);
      moved += x.data()[i] > 0 && x.data()[i] != y.data()[i];
    }
  }
  EXPECT_GT(moved, pixels / 20) << "the textured synthetic views should move many of the random network's depths";
  EXPECT_GT(dropped, 0u) << "somewhere the random network's depth should have no NCC peak near it";
  EXPECT_LT(dropped, pixels - moved);

  // The network's depth before the refinement is kept beside it, without the depths the refinement dropped, and
  // each geometric depth is one of the candidates (the refined, the unrefined, the sweeps').
  size_t from_unrefined = 0;
  for (const View& view : a.views()) {
    const MatFile unrefined = ReadMatFile(a.DepthMapPath(view.name, "unrefined"), 1);
    const MatFile plain_depth = ReadMatFile(b.DepthMapPath(view.name, "photometric"), 1);
    const MatFile refined_depth = ReadMatFile(a.DepthMapPath(view.name, "photometric"), 1);
    for (size_t i = 0; i < unrefined.data().size(); ++i) {
      ASSERT_EQ(unrefined.data()[i], refined_depth.data()[i] > 0 ? plain_depth.data()[i] : 0.0f)
          << view.name << " pixel " << i;
    }
    const MatFile geometric = ReadMatFile(a.DepthMapPath(view.name, "geometric"), 1);
    const MatFile sweep = ReadMatFile(a.DepthMapPath(view.name, "sweep"), 1);
    const MatFile fine = ReadMatFile(a.DepthMapPath(view.name, "sweep_1"), 1);
    const MatFile wide = ReadMatFile(a.DepthMapPath(view.name, "sweep_2"), 1);
    for (size_t i = 0; i < geometric.data().size(); ++i) {
      const float d = geometric.data()[i];
      if (!(d > 0)) continue;
      EXPECT_TRUE(d == refined_depth.data()[i] || d == unrefined.data()[i] || d == sweep.data()[i] ||
                  d == fine.data()[i] || d == wide.data()[i])
          << view.name << " pixel " << i;
      from_unrefined += d != refined_depth.data()[i] && d == unrefined.data()[i];
    }
    EXPECT_FALSE(fs::exists(b.DepthMapPath(view.name, "unrefined"))) << "no refinement, nothing to keep";
  }
  EXPECT_GT(from_unrefined, 0u) << "somewhere the sources should agree with the network's own depth";

  // A later run without the refinement removes the kept maps: they would be stale candidates.
  plain.workspace_path = refined_path;
  plain.overwrite = true;
  ASSERT_EQ(RunStereo(plain).Count(StereoViewReport::Status::kDone), 5u);
  for (const View& view : a.views()) EXPECT_FALSE(fs::exists(a.DepthMapPath(view.name, "unrefined"))) << view.name;
}

// The plane sweep's depths of every network view are written beside the network's (the sweep method's own map,
// exactly, and two more with a fine and a wide window) and the geometric filter takes one where the sources agree
// with it more; with fewer windows, or turned off, the ones no longer made are removed.
TEST_F(StereoCommand, PlaneSweepDepthIsAFurtherCandidateOfTheFilter) {
  const std::string network_path = CopyWorkspace("with_sweep"), sweep_path = CopyWorkspace("sweep_only");
  StereoOptions network = SmallStereo(network_path, weights_), sweep = SmallStereo(sweep_path, weights_);
  ASSERT_TRUE(network.sweep_candidate);  // the default
  ASSERT_EQ(network.extra_sweep_window_shares.size(), 2u);
  // At 128 px the default fine window (1.4 %) rounds to the main one's 5x5: these give 11x11 and 19x19.
  network.extra_sweep_window_shares = {0.09, 0.15};
  network.sweep_candidate_num_planes = -1;  // the plane_sweep method's planes: the candidate is its map exactly
  sweep.method = "plane_sweep";
  ASSERT_EQ(RunStereo(network).Count(StereoViewReport::Status::kDone), 5u);
  ASSERT_EQ(RunStereo(sweep).Count(StereoViewReport::Status::kDone), 5u);
  const Workspace a(network_path), b(sweep_path);
  size_t from_sweep = 0, from_extra = 0, kept = 0;
  for (const View& view : a.views()) {
    const MatFile candidate = ReadMatFile(a.DepthMapPath(view.name, "sweep"), 1);
    const MatFile fine = ReadMatFile(a.DepthMapPath(view.name, "sweep_1"), 1);
    const MatFile wide = ReadMatFile(a.DepthMapPath(view.name, "sweep_2"), 1);
    EXPECT_NE(fine.data(), candidate.data()) << view.name << ": another window, other depths";
    EXPECT_NE(wide.data(), candidate.data()) << view.name;
    const MatFile sweep_depth = ReadMatFile(b.DepthMapPath(view.name, "photometric"), 1);
    ASSERT_EQ(candidate.width(), ReadMatFile(a.DepthMapPath(view.name, "photometric"), 1).width());
    EXPECT_EQ(candidate.data(), sweep_depth.data()) << view.name;
    EXPECT_FALSE(fs::exists(b.DepthMapPath(view.name, "sweep"))) << "the sweep is no candidate of itself";
    EXPECT_FALSE(fs::exists(a.DepthMapPath(view.name, "unrefined"))) << "the default keeps no unrefined map";
    const MatFile refined = ReadMatFile(a.DepthMapPath(view.name, "photometric"), 1);
    const MatFile geometric = ReadMatFile(a.DepthMapPath(view.name, "geometric"), 1);
    for (size_t i = 0; i < geometric.data().size(); ++i) {
      const float d = geometric.data()[i];
      if (!(d > 0)) continue;
      ++kept;
      EXPECT_TRUE(d == refined.data()[i] || d == candidate.data()[i] || d == fine.data()[i] || d == wide.data()[i])
          << view.name << " pixel " << i;
      from_sweep += d != refined.data()[i] && d == candidate.data()[i];
      from_extra += d != refined.data()[i] && d != candidate.data()[i];
    }
  }
  EXPECT_GT(from_extra, 0u) << "somewhere the sources should agree best with a fine or a wide window";
  // The random network's depths are wrong; the refinement mends some, the sweep's candidate many others
  // (measured: 20 % of the kept depths are the sweep's alone).
  EXPECT_GT(from_sweep, kept / 10) << from_sweep << " of " << kept;

  // A third further window writes sweep_3, and the filter reads it as it reads the others.
  network.extra_sweep_window_shares = {0.09, 0.15, 0.2};
  network.overwrite = true;
  ASSERT_EQ(RunStereo(network).Count(StereoViewReport::Status::kDone), 5u);
  EXPECT_TRUE(fs::exists(a.DepthMapPath(a.view(0).name, "sweep_3")));
  const std::string filter_record = ReadFileBytes(FilterRecordPath(a, "geometric"));
  EXPECT_NE(filter_record.find("alternative_types=unrefined,sweep,sweep_1,sweep_2,sweep_3\n"), std::string::npos)
      << filter_record;

  network.extra_sweep_window_shares = {0.014};
  ASSERT_EQ(RunStereo(network).Count(StereoViewReport::Status::kDone), 5u);
  for (const View& view : a.views()) {
    EXPECT_TRUE(fs::exists(a.DepthMapPath(view.name, "sweep_1"))) << view.name;
    EXPECT_FALSE(fs::exists(a.DepthMapPath(view.name, "sweep_2"))) << view.name << ": stale, it would be a candidate";
    EXPECT_FALSE(fs::exists(a.DepthMapPath(view.name, "sweep_3"))) << view.name;
  }
  network.sweep_candidate = false;
  ASSERT_EQ(RunStereo(network).Count(StereoViewReport::Status::kDone), 5u);
  for (const View& view : a.views()) {
    for (const char* type : {"sweep", "sweep_1", "sweep_2"}) {
      EXPECT_FALSE(fs::exists(a.DepthMapPath(view.name, type))) << view.name << " " << type;
    }
  }
}

// The quality preset is the defaults with the network's third iteration, the refinement's finer first round and the
// adaptation on whole views; each view's record says so, and a given option still beats the preset's.
TEST_F(StereoCommand, QualityPresetRunsTheThirdIterationAndTheFinerSearch) {
  const std::string path = CopyWorkspace("quality");
  const Workspace workspace(path);
  const std::string view = workspace.view(0).name;
  const std::string common = " --PointMVSNet.num_depth_planes 16 --PointMVSNet.weights_path " + weights_ +
                             " --image_names " + view + " --PatchMatchStereo.geom_consistency 0 --workspace_path " +
                             path;
  std::string log;
  ASSERT_EQ(RunShell(kBinary + " patch_match_stereo" + common, &log), 0) << log;
  std::string record = ReadFileBytes(MapRecordPath(workspace, view));
  EXPECT_NE(record.find("iterations 2,"), std::string::npos) << record;
  EXPECT_NE(record.find("refinement.search=0.40000000000000002,12,4\n"), std::string::npos) << record;
  EXPECT_NE(record.find(", crop 0.5,"), std::string::npos) << record;
  ASSERT_EQ(RunShell(kBinary + " patch_match_stereo --PatchMatchStereo.preset quality" + common, &log), 0) << log;
  EXPECT_NE(log.find("Preset: quality"), std::string::npos) << log;
  EXPECT_NE(log.find("Recomputing"), std::string::npos) << "the preset's maps are other maps\n" << log;
  record = ReadFileBytes(MapRecordPath(workspace, view));
  EXPECT_NE(record.find("iterations 3,"), std::string::npos) << record;
  EXPECT_NE(record.find("refinement.search=0.40000000000000002,24,4\n"), std::string::npos) << record;
  EXPECT_NE(record.find(", crop 1,"), std::string::npos) << record;
  ASSERT_EQ(RunShell(kBinary +
                         " patch_match_stereo --PatchMatchStereo.preset quality "
                         "--PhotometricRefinement.steps_per_side 16" +
                         common,
                     &log),
            0)
      << log;
  record = ReadFileBytes(MapRecordPath(workspace, view));
  EXPECT_NE(record.find("refinement.search=0.40000000000000002,16,4\n"), std::string::npos) << record;
  EXPECT_NE(record.find("iterations 3,"), std::string::npos) << record;
}

TEST_F(StereoCommand, FastPresetIsTheSweepsAndTheirChoiceWithoutTheNetwork) {
  const std::string fast_path = CopyWorkspace("fast"), sweep_path = CopyWorkspace("one_sweep");
  // Weights that do not exist: neither run may load the network.
  const std::string common = " --PointMVSNet.num_depth_planes 16 --PointMVSNet.weights_path " + fast_path +
                             "/no_such.weights --workspace_path ";
  std::string log;
  ASSERT_EQ(RunShell(kBinary + " patch_match_stereo --PatchMatchStereo.preset fast" + common + fast_path, &log), 0)
      << log;
  EXPECT_NE(log.find("Preset: fast"), std::string::npos) << log;
  EXPECT_NE(log.find("Further candidate sweep_1: plane-sweep NCC"), std::string::npos) << log;
  // At 128 px the fine window rounds to the main one's: two distinct windows, in one pass.
  EXPECT_NE(log.find("plane_sweep x2"), std::string::npos) << "one pass for the windows\n" << log;
  std::string sweep_log;
  ASSERT_EQ(RunShell(kBinary + " patch_match_stereo --PatchMatchStereo.method plane_sweep --PlaneSweep.num_planes 48" +
                         common + sweep_path,
                     &sweep_log),
            0)
      << sweep_log;
  const Workspace fast(fast_path), sweep(sweep_path);
  EXPECT_NE(ReadFileBytes(MapRecordPath(fast, fast.view(0).name)).find("plane_sweep.num_planes=48\n"),
            std::string::npos)
      << "the preset's planes, not --PointMVSNet.num_depth_planes";
  size_t kept = 0, from_extra = 0;
  for (const View& view : fast.views()) {
    const MatFile depth = ReadMatFile(fast.DepthMapPath(view.name, "photometric"), 1);
    EXPECT_EQ(depth.data(), ReadMatFile(sweep.DepthMapPath(view.name, "photometric"), 1).data())
        << view.name << ": the view's map is the one plane sweep's";
    EXPECT_FALSE(fs::exists(sweep.DepthMapPath(view.name, "sweep_1"))) << "one sweep by itself has no candidates";
    EXPECT_FALSE(fs::exists(fast.DepthMapPath(view.name, "sweep"))) << "the sweep is no candidate of itself";
    const MatFile fine = ReadMatFile(fast.DepthMapPath(view.name, "sweep_1"), 1);
    const MatFile wide = ReadMatFile(fast.DepthMapPath(view.name, "sweep_2"), 1);
    EXPECT_NE(wide.data(), depth.data()) << view.name << ": another window, other depths";
    const MatFile geometric = ReadMatFile(fast.DepthMapPath(view.name, "geometric"), 1);
    for (size_t i = 0; i < geometric.data().size(); ++i) {
      const float d = geometric.data()[i];
      if (!(d > 0)) continue;
      ++kept;
      EXPECT_TRUE(d == depth.data()[i] || d == fine.data()[i] || d == wide.data()[i]) << view.name << " pixel " << i;
      from_extra += d != depth.data()[i];
    }
  }
  EXPECT_GT(kept, 0u);
  EXPECT_GT(from_extra, 0u) << "somewhere the sources should agree best with a fine or a wide window";

  // A given option beats the preset's: one sweep again, and the candidates of the earlier run (and a stale "sweep"
  // of a network run) are removed, or the filter would read them.
  for (const View& view : fast.views()) {
    fs::copy_file(fast.DepthMapPath(view.name, "sweep_1"), fast.DepthMapPath(view.name, "sweep"));
  }
  ASSERT_EQ(RunShell(kBinary +
                         " patch_match_stereo --PatchMatchStereo.preset fast --overwrite 1 "
                         "--PlaneSweep.extra_window_shares none" +
                         common + fast_path,
                     &log),
            0)
      << log;
  for (const View& view : fast.views()) {
    for (const char* type : {"sweep", "sweep_1", "sweep_2"}) {
      EXPECT_FALSE(fs::exists(fast.DepthMapPath(view.name, type))) << view.name << " " << type;
    }
    EXPECT_EQ(ReadFileBytes(fast.DepthMapPath(view.name, "geometric")),
              ReadFileBytes(sweep.DepthMapPath(view.name, "geometric")))
        << view.name;
  }
  EXPECT_EQ(RunShell(kBinary + " patch_match_stereo --PatchMatchStereo.preset quick" + common + fast_path, &log), 1);
  EXPECT_NE(log.find("--PatchMatchStereo.preset must be default | fast | quality, got 'quick'"), std::string::npos)
      << log;
  EXPECT_EQ(RunShell(kBinary + " patch_match_stereo --PlaneSweep.extra_window_shares 0.05" + common + fast_path, &log),
            1);
  EXPECT_NE(log.find("--PlaneSweep.extra_window_shares needs --PatchMatchStereo.method plane_sweep"), std::string::npos)
      << log;
}

TEST_F(StereoCommand, KilledRunResumesToTheSameMaps) {
  const std::string reference_path = CopyWorkspace("uninterrupted");
  RunStereo(SmallStereo(reference_path, weights_));
  const auto expected = MapBytes(reference_path);

  const std::string workspace_path = CopyWorkspace("killed");
  const std::string command = kBinary + " patch_match_stereo --workspace_path " + workspace_path +
                              " --PointMVSNet.weights_path " + weights_ +
                              " --PointMVSNet.num_depth_planes 16 --PointMVSNet.num_iterations 2"
                              " --PointMVSNet.num_source_views 2";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    setpgid(0, 0);
    execl("/bin/sh", "sh", "-c", (command + " > /dev/null 2>&1").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it once the first view's maps are there and before the last view is done.
  const Workspace workspace(workspace_path);
  const std::string first = workspace.DepthMapPath(workspace.view(0).name, "photometric");
  const std::string last = workspace.DepthMapPath(workspace.view(4).name, "photometric");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(first) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(-child, SIGKILL);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  // The shell may have forked the binary: its view lock goes only when that grandchild is gone too (a run that
  // still sees the lock leaves the view to it, as it must), so wait until nothing of the group is left.
  while (kill(-child, 0) == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(fs::exists(first));
  ASSERT_FALSE(fs::exists(last)) << "the run finished before it could be killed";

  const StereoReport resumed = RunStereo(SmallStereo(workspace_path, weights_));
  EXPECT_GE(resumed.Count(StereoViewReport::Status::kSkipped), 1u);
  EXPECT_GE(resumed.Count(StereoViewReport::Status::kDone), 1u);
  // Leftover temporaries of the killed writer are not maps; the maps equal the uninterrupted run's.
  EXPECT_EQ(MapBytes(workspace_path), expected);
}

TEST_F(StereoCommand, ShardsTogetherEqualOneRun) {
  const std::string reference_path = CopyWorkspace("one_run");
  RunStereo(SmallStereo(reference_path, weights_));
  const std::string workspace_path = CopyWorkspace("sharded");
  StereoOptions shard0 = SmallStereo(workspace_path, weights_);
  shard0.shard_index = 0;
  shard0.shard_count = 2;
  const StereoReport first = RunStereo(shard0);
  EXPECT_EQ(first.Count(StereoViewReport::Status::kDone), 3u);
  EXPECT_FALSE(first.geometric_filter_ran);  // deferred: shard 1 has not run yet
  EXPECT_NE(first.geometric_filter_note.find("2 views have no maps yet"), std::string::npos)
      << first.geometric_filter_note;
  EXPECT_EQ(first.ExitCode(), 0);
  EXPECT_FALSE(fs::exists(workspace_path + "/stereo/fusion.cfg"));  // no half list to fuse
  StereoOptions shard1 = shard0;
  shard1.shard_index = 1;
  const StereoReport second = RunStereo(shard1);
  EXPECT_EQ(second.Count(StereoViewReport::Status::kDone), 2u);
  // The shard that finished last filtered every view, not only its own, and listed all in fusion.cfg.
  EXPECT_TRUE(second.geometric_filter_ran);
  EXPECT_EQ(second.fused_views.size(), 5u);
  EXPECT_EQ(MapBytes(workspace_path), MapBytes(reference_path));
  EXPECT_EQ(ReadFileBytes(workspace_path + "/stereo/fusion.cfg"), ReadFileBytes(reference_path + "/stereo/fusion.cfg"));
}

// The statistics adaptation runs once for a workspace: a second shard and a resumed run reuse its file, so shards
// give the maps of one process; the adapted network's maps differ from the base weights'.
TEST_F(StereoCommand, AdaptedStatisticsAreSharedByShardsAndReused) {
  const std::string plain_path = CopyWorkspace("not_adapted");
  StereoOptions plain = SmallStereo(plain_path, weights_);
  plain.adapt_statistics = false;
  RunStereo(plain);
  EXPECT_FALSE(fs::exists(plain_path + "/stereo/point_mvsnet.adapted.weights"));
  const std::string reference_path = CopyWorkspace("adapted_one_run");
  StereoOptions adapted = SmallStereo(reference_path, weights_);
  adapted.adapt_statistics = true;
  EXPECT_EQ(RunStereo(adapted).ExitCode(), 0);
  const std::string adapted_weights = reference_path + "/stereo/point_mvsnet.adapted.weights";
  ASSERT_TRUE(fs::exists(adapted_weights));
  const std::map<std::string, std::string> one_run = MapBytes(reference_path);
  const Workspace workspace(reference_path);
  const std::string first_map =
      fs::relative(workspace.DepthMapPath(workspace.view(0).name, "photometric"), reference_path).string();
  EXPECT_NE(one_run.at(first_map), MapBytes(plain_path).at(first_map));

  const std::string workspace_path = CopyWorkspace("adapted_shards");
  for (int shard = 0; shard < 2; ++shard) {
    StereoOptions options = SmallStereo(workspace_path, weights_);
    options.adapt_statistics = true;
    options.shard_index = shard;
    options.shard_count = 2;
    EXPECT_EQ(RunStereo(options).ExitCode(), 0);
  }
  EXPECT_EQ(ReadFileBytes(workspace_path + "/stereo/point_mvsnet.adapted.weights"), ReadFileBytes(adapted_weights));
  EXPECT_EQ(MapBytes(workspace_path), one_run);

  // A recomputed view uses the file as it is.
  const auto written = fs::last_write_time(adapted_weights);
  fs::remove(workspace.DepthMapPath(workspace.view(1).name, "photometric"));
  EXPECT_EQ(RunStereo(adapted).ExitCode(), 0);
  EXPECT_EQ(fs::last_write_time(adapted_weights), written);
  EXPECT_EQ(MapBytes(reference_path), one_run);
}

TEST_F(StereoCommand, ViewRangesRunOneAfterTheOtherEqualOneRun) {
  const std::string reference_path = CopyWorkspace("one_run_ranges");
  RunStereo(SmallStereo(reference_path, weights_));
  const std::string workspace_path = CopyWorkspace("ranges");
  StereoOptions head = SmallStereo(workspace_path, weights_);
  head.last_view = 2;
  StereoOptions tail = SmallStereo(workspace_path, weights_);
  tail.first_view = 2;
  // The tail first, then the head: the head's run completes the workspace and filters all views.
  EXPECT_FALSE(RunStereo(tail).geometric_filter_ran);
  const StereoReport last = RunStereo(head);
  EXPECT_TRUE(last.geometric_filter_ran);
  EXPECT_EQ(MapBytes(workspace_path), MapBytes(reference_path));
  EXPECT_EQ(ReadFusionConfig(workspace_path + "/stereo/fusion.cfg").size(), 5u);
}

TEST_F(StereoCommand, AViewHeldByAConcurrentRunIsLeftToItAndTheFilterWaitsForIt) {
  const std::string workspace_path = CopyWorkspace("concurrent");
  const Workspace workspace(workspace_path);
  const std::string held_name = workspace.view(2).name;
  // Another process holds the view's lock, as a concurrent run computing it would.
  LockHoldingChild holder(workspace_path + "/stereo/locks/" + held_name + ".lock");
  const StereoReport report = RunStereo(SmallStereo(workspace_path, weights_));
  holder.Kill();
  EXPECT_EQ(report.Count(StereoViewReport::Status::kDone), 4u);
  EXPECT_EQ(report.Count(StereoViewReport::Status::kBusy), 1u);
  EXPECT_FALSE(fs::exists(workspace.DepthMapPath(held_name, "photometric")));
  EXPECT_FALSE(report.geometric_filter_ran);  // it waits for the view the other run computes
  EXPECT_NE(report.geometric_filter_note.find(held_name), std::string::npos) << report.geometric_filter_note;
  // The holder died without finishing: its lock went with it, and a rerun completes and filters everything.
  const StereoReport rerun = RunStereo(SmallStereo(workspace_path, weights_));
  EXPECT_EQ(rerun.Count(StereoViewReport::Status::kDone), 1u);
  EXPECT_TRUE(rerun.geometric_filter_ran);
  EXPECT_EQ(rerun.fused_views.size(), 5u);
}

TEST_F(StereoCommand, EmptyWorkspaceAndMissingStereoFolder) {
  const std::string empty = *root_ / "empty";
  fs::create_directories(empty);
  EXPECT_NE(ErrorOf([&] { RunStereo(SmallStereo(empty, weights_)); }).find("missing sparse/ folder"),
            std::string::npos);
  const std::string workspace_path = CopyWorkspace("no_stereo");
  fs::remove_all(workspace_path + "/stereo");
  const std::string error = ErrorOf([&] { RunStereo(SmallStereo(workspace_path, weights_)); });
  EXPECT_NE(error.find("missing stereo/ folder"), std::string::npos) << error;
}

TEST_F(StereoCommand, ViewsWithoutSourcesOrDepthRangeFailAloneOthersAreProcessed) {
  const std::string workspace_path = CopyWorkspace("bad_views");
  SparseModel model = ReadSparseModel(workspace_path + "/sparse");
  // View 4 keeps no observations at all (no shared points: no sources); view 2 keeps 3 (no depth range).
  auto strip = [&](uint32_t image_id, size_t keep) {
    Image& image = model.images.at(image_id);
    for (size_t i = keep; i < image.point3D_ids.size(); ++i) {
      if (image.point3D_ids[i] == kInvalidPoint3DId) continue;
      auto& track = model.points3D.at(image.point3D_ids[i]).track;
      track.erase(std::remove_if(track.begin(), track.end(),
                                 [&](const TrackElement& e) { return e.image_id == image_id && e.point2D_idx == i; }),
                  track.end());
      image.point3D_ids[i] = kInvalidPoint3DId;
    }
  };
  strip(4, 0);
  strip(2, 3);
  WriteSparseModelBinary(model, workspace_path + "/sparse");
  const StereoReport report = RunStereo(SmallStereo(workspace_path, weights_));
  EXPECT_EQ(report.Count(StereoViewReport::Status::kDone), 3u);
  ASSERT_EQ(report.Count(StereoViewReport::Status::kFailed), 2u);
  const Workspace workspace(workspace_path);
  for (const auto& view : report.views) {
    if (view.name == workspace.view(3).name)
      EXPECT_NE(view.message.find("no source views"), std::string::npos) << view.message;
    if (view.name == workspace.view(1).name) {
      EXPECT_NE(view.message.find(view.name), std::string::npos) << view.message;
      EXPECT_NE(view.message.find("3"), std::string::npos) << view.message;
    }
  }
  EXPECT_FALSE(fs::exists(workspace.DepthMapPath(workspace.view(3).name, "photometric")));
  EXPECT_TRUE(fs::exists(workspace.DepthMapPath(workspace.view(0).name, "photometric")));
}

TEST_F(StereoCommand, CorruptOrMismatchedWeightsAreClearErrors) {
  const std::string workspace_path = CopyWorkspace("bad_weights");
  const std::string corrupt = *root_ / "corrupt.weights";
  const std::string bytes = ReadFileBytes(weights_);
  WriteFileBytes(corrupt, bytes.substr(0, bytes.size() / 2));
  std::string error = ErrorOf([&] { RunStereo(SmallStereo(workspace_path, corrupt)); });
  EXPECT_NE(error.find("corrupt.weights"), std::string::npos) << error;
  EXPECT_EQ(MapBytes(workspace_path).size(), 0u);

  // The configuration in the file says 4 coordinate copies; the tensors were made for 8.
  std::string mismatched = bytes;
  const size_t at = mismatched.find("coordinate_tiling=8");
  ASSERT_NE(at, std::string::npos);
  mismatched.replace(at, 19, "coordinate_tiling=4");
  WriteFileBytes(*root_ / "other_config.weights", mismatched);
  error = ErrorOf([&] { RunStereo(SmallStereo(workspace_path, *root_ / "other_config.weights")); });
  EXPECT_NE(error.find("other_config.weights"), std::string::npos) << error;
  EXPECT_NE(error.find("shape"), std::string::npos) << error;
  EXPECT_EQ(MapBytes(workspace_path).size(), 0u);

  error = ErrorOf([&] { RunStereo(SmallStereo(workspace_path, *root_ / "missing.weights")); });
  EXPECT_NE(error.find("weights file not found"), std::string::npos) << error;
}

TEST_F(StereoCommand, UnwritableOutputFolderFailsCleanly) {
  const std::string workspace_path = CopyWorkspace("unwritable");
  // A file where the depth_maps folder should be (permissions do not stop root).
  WriteFileBytes(workspace_path + "/stereo/depth_maps", "in the way");
  const std::string error = ErrorOf([&] { RunStereo(SmallStereo(workspace_path, weights_)); });
  EXPECT_NE(error.find("stereo/depth_maps: cannot create the output folder"), std::string::npos) << error;
  EXPECT_EQ(MapBytes(workspace_path).size(), 0u);
  EXPECT_EQ(CountTemporaryFiles(workspace_path), 0);
}

}  // namespace
}  // namespace mvs

namespace mvs {
namespace {

TEST_F(StereoCommand, BatchContinuesPastAFailingSceneAndPrintsATable) {
  const std::string batch_root = *root_ / "batch";
  fs::create_directories(batch_root);
  const std::string good = CopyWorkspace("batch/scene_a");
  const std::string bad = CopyWorkspace("batch/scene_b");
  fs::remove_all(bad + "/images");  // a broken scene: its images are gone
  std::string log;
  const int status = RunShell(kBinary + " batch --root_path " + batch_root + " --PointMVSNet.weights_path " + weights_ +
                                  " --PointMVSNet.num_depth_planes 16 --PointMVSNet.num_iterations 2"
                                  " --PointMVSNet.num_source_views 2",
                              &log);
  EXPECT_EQ(status, 2) << log;
  // Both scenes appear in the final table; the broken one with the reason.
  const size_t table = log.find("scene ");
  ASSERT_NE(table, std::string::npos) << log;
  EXPECT_NE(log.find("scene_a", table), std::string::npos) << log;
  EXPECT_NE(log.find("scene_b", table), std::string::npos) << log;
  EXPECT_NE(log.find("images the selected views need are missing"), std::string::npos) << log;
  // The good scene was processed although the other failed (sorted: a before b, but b failing must not stop it).
  const Workspace workspace(good);
  for (const View& view : workspace.views()) {
    EXPECT_TRUE(fs::exists(workspace.DepthMapPath(view.name, "photometric"))) << view.name;
  }
}

TEST_F(StereoCommand, ImportRejectsADepthMapOfTheWrongSizeAndWritesNothing) {
  const std::string workspace_path = CopyWorkspace("import");
  const std::string input = *root_ / "import_maps";
  fs::create_directories(input);
  const Workspace workspace(workspace_path);
  for (const View& view : workspace.views()) {
    const MatFile gt = ReadGroundTruthDepth(workspace, view.name);
    WriteMatFile(input + "/" + view.name + ".bin", gt);
  }
  WriteMatFile(input + "/" + workspace.view(2).name + ".bin", MatFile(10, 10, 1, 1.0f));
  std::string log;
  EXPECT_EQ(
      RunShell(kBinary + " import_depth_maps --workspace_path " + workspace_path + " --input_path " + input, &log), 1);
  EXPECT_NE(log.find(workspace.view(2).name + ".bin: depth map is 10x10"), std::string::npos) << log;
  EXPECT_EQ(MapBytes(workspace_path).size(), 0u);
  // NaN depths are refused the same way, naming the pixel.
  std::string bytes = ReadFileBytes(workspace_path + "/gt/depth_maps/" + workspace.view(2).name + ".bin");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&bytes[bytes.size() - sizeof(float)], &nan, sizeof(float));
  WriteFileBytes(input + "/" + workspace.view(2).name + ".bin", bytes);
  log.clear();
  EXPECT_EQ(
      RunShell(kBinary + " import_depth_maps --workspace_path " + workspace_path + " --input_path " + input, &log), 1);
  EXPECT_NE(log.find("non-finite value"), std::string::npos) << log;
  EXPECT_EQ(MapBytes(workspace_path).size(), 0u);
}

}  // namespace
}  // namespace mvs
