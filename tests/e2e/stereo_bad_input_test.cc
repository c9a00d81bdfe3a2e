// SPDX-License-Identifier: BSD-3-Clause
// patch_match_stereo against what a hostile but realistic user does to a workspace: maps that do not read
// back, folders that cannot be written, devices that do not exist, configurations that select nothing,
// COLMAP's own option list, leftovers of killed runs. Each case exits with the documented status (1: nothing
// written; 2: some views without maps; 0: all done) and says why.
#include "colmap_plugin/commands/stereo_options.h"
#include "colmap_plugin/formats/map_record.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/workspace.h"
#include "tests/e2e/stereo_command_fixture.h"
#include "view_selection/view_score.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <thread>
#include <utility>
#include <vector>

namespace mvs {
namespace {

namespace fs = std::filesystem;

TEST_F(StereoCommand, ResumeRecomputesMapsThatDoNotReadBackAndSaysSo) {
  const std::string reference_path = CopyWorkspace("resume_reference");
  RunStereo(SmallStereo(reference_path, weights_));
  const std::string workspace_path = CopyWorkspace("resume_damaged");
  RunStereo(SmallStereo(workspace_path, weights_));
  const Workspace workspace(workspace_path);
  // A truncated depth map, a normal map whose header lies about its size, a confidence map with a NaN.
  const std::string truncated = workspace.DepthMapPath(workspace.view(0).name, "photometric");
  const std::string bytes = ReadFileBytes(truncated);
  WriteFileBytes(truncated, bytes.substr(0, bytes.size() / 2));
  const std::string lying = workspace.NormalMapPath(workspace.view(1).name, "photometric");
  std::string normal_bytes = ReadFileBytes(lying);
  const size_t header_end = normal_bytes.find("&3&") + 3;
  const MatFile normals = ReadMatFile(lying, 3);
  normal_bytes.replace(0, header_end,
                       std::to_string(normals.width() + 1) + "&" + std::to_string(normals.height()) + "&3&");
  WriteFileBytes(lying, normal_bytes);
  const std::string nan_path = workspace.ConfidenceMapPath(workspace.view(2).name);
  std::string confidence_bytes = ReadFileBytes(nan_path);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&confidence_bytes[confidence_bytes.size() - sizeof(float)], &nan, sizeof(float));
  WriteFileBytes(nan_path, confidence_bytes);
  // Candidates of the geometric filter (the plane sweep's depth, and the wide window's of another view), truncated.
  const std::string sweep = workspace.DepthMapPath(workspace.view(3).name, "sweep");
  const std::string sweep_bytes = ReadFileBytes(sweep);
  WriteFileBytes(sweep, sweep_bytes.substr(0, sweep_bytes.size() - 7));
  const std::string wide_sweep = workspace.DepthMapPath(workspace.view(4).name, "sweep_2");
  const std::string wide_bytes = ReadFileBytes(wide_sweep);
  ASSERT_FALSE(wide_bytes.empty()) << wide_sweep;
  WriteFileBytes(wide_sweep, wide_bytes.substr(0, wide_bytes.size() - 7));

  std::string log;
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  for (const std::string& path : {truncated, lying, nan_path, sweep, wide_sweep}) {
    EXPECT_NE(log.find("Recomputing: " + path), std::string::npos) << path << "\n" << log;
  }
  EXPECT_NE(log.find("5 views done, 0 skipped"), std::string::npos) << log;
  // The repaired workspace equals the undamaged run, geometric maps included.
  EXPECT_EQ(MapBytes(workspace_path), MapBytes(reference_path));
}

TEST_F(StereoCommand, AReadOnlyOutputFolderStopsTheRunBeforeAnyWork) {
  const std::string workspace_path = CopyWorkspace("read_only");
  const std::string depth_maps = workspace_path + "/stereo/depth_maps";
  fs::create_directories(depth_maps);
  fs::create_directories(workspace_path + "/stereo/normal_maps");
  fs::create_directories(workspace_path + "/stereo/confidence_maps");
  // Root ignores permission bits: the run is made as `nobody`, with everything but depth_maps writable.
  for (const auto& entry : fs::recursive_directory_iterator(workspace_path)) {
    fs::permissions(entry.path(), fs::perms::all, fs::perm_options::add);
  }
  fs::permissions(workspace_path, fs::perms::all, fs::perm_options::add);
  fs::permissions(depth_maps,
                  fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                      fs::perms::others_read | fs::perms::others_exec,
                  fs::perm_options::replace);
  const std::string as_user = geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
  std::string log;
  EXPECT_EQ(RunShell(as_user + SmallCommand(workspace_path, weights_), &log), 1) << log;
  EXPECT_NE(log.find(depth_maps + ": the output folder is not writable"), std::string::npos) << log;
  EXPECT_EQ(log.find("Processing view"), std::string::npos) << log;  // found before the network ran
  EXPECT_EQ(CountMapFiles(workspace_path), 0u);
  EXPECT_EQ(CountTemporaryFiles(workspace_path), 0);
}

TEST_F(StereoCommand, AMissingImageStopsTheRunBeforeWorkUnlessMissingFilesAreAllowed) {
  const std::string workspace_path = CopyWorkspace("missing_image");
  RunStereo(SmallStereo(workspace_path, weights_));
  const Workspace workspace(workspace_path);
  const std::string missing_name = workspace.view(3).name;
  // One view's maps are gone and so is its image; another view's depth map is corrupt.
  for (const std::string& path :
       {workspace.DepthMapPath(missing_name, "photometric"), workspace.NormalMapPath(missing_name, "photometric"),
        workspace.ConfidenceMapPath(missing_name)}) {
    fs::remove(path);
  }
  fs::remove(workspace.view(3).image_path);
  const std::string corrupt = workspace.DepthMapPath(workspace.view(0).name, "photometric");
  WriteFileBytes(corrupt, "garbage");
  const auto before = MapBytes(workspace_path);
  std::string log;
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 1) << log;
  EXPECT_NE(log.find(workspace.view(3).image_path), std::string::npos) << log;
  EXPECT_NE(log.find("allow_missing_files"), std::string::npos) << log;
  EXPECT_EQ(MapBytes(workspace_path), before);  // nothing written

  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PatchMatchStereo.allow_missing_files 1", &log), 0)
      << log;
  EXPECT_NE(log.find("skipped: " + missing_name), std::string::npos) << log;  // in the summary
  EXPECT_NE(log.find("Recomputing: " + corrupt), std::string::npos) << log;
  EXPECT_NO_THROW(ReadMatFile(corrupt, 1));
  const std::vector<std::string> fused = ReadFusionConfig(workspace.FusionConfigPath());
  EXPECT_EQ(fused.size(), 4u);
  EXPECT_EQ(std::count(fused.begin(), fused.end(), missing_name), 0);
}

TEST_F(StereoCommand, AMissingImageNoSelectedViewNeedsDoesNotStopTheRun) {
  const std::string workspace_path = CopyWorkspace("unrelated_missing_image");
  const Workspace workspace(workspace_path);
  const View& reference = workspace.view(0);
  std::set<std::string> needed = {reference.name};
  PatchMatchEntry entry;
  for (const PatchMatchEntry& candidate : workspace.ReadPatchMatchEntries()) {
    if (candidate.reference == reference.name) entry = candidate;
  }
  ASSERT_EQ(entry.reference, reference.name);
  const auto selection = SelectSourceViews(workspace, entry);
  for (size_t i = 0; i < 2 && i < selection.sources.size(); ++i) needed.insert(selection.sources[i].name);
  std::string unrelated;
  for (const View& view : workspace.views()) {
    if (!needed.count(view.name)) unrelated = view.image_path;
  }
  ASSERT_FALSE(unrelated.empty());
  fs::remove(unrelated);
  std::string log;
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --image_names " + reference.name, &log), 0) << log;
  EXPECT_TRUE(fs::exists(workspace.DepthMapPath(reference.name, "photometric")));
}

TEST_F(StereoCommand, ACudaDeviceThatIsNotThereIsAnError) {
  if (DepthEstimator::NumCudaDevices() > 0) GTEST_SKIP() << "this machine has CUDA";
  const std::string workspace_path = CopyWorkspace("no_cuda");
  std::string log;
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PointMVSNet.device cuda", &log), 1) << log;
  EXPECT_NE(log.find("--PointMVSNet.device cuda: there is no CUDA device here"), std::string::npos) << log;
  EXPECT_EQ(CountMapFiles(workspace_path), 0u);
  // COLMAP scripts pass a GPU index by habit: on the CPU it is said to have no effect, and the run works.
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PatchMatchStereo.gpu_index 0", &log), 0) << log;
  EXPECT_NE(log.find("gpu_index 0 has no effect"), std::string::npos) << log;
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PatchMatchStereo.gpu_index x", &log), 1) << log;
  EXPECT_NE(log.find("--PatchMatchStereo.gpu_index must be"), std::string::npos) << log;
}

TEST_F(StereoCommand, ARunThatWouldDoNothingIsAnError) {
  const std::string workspace_path = CopyWorkspace("nothing");
  const Workspace workspace(workspace_path);
  const std::string config = workspace.PatchMatchConfigPath();
  const std::string original = ReadFileBytes(config);
  std::string log;
  WriteFileBytes(config, "");
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 1) << log;
  EXPECT_NE(log.find("patch-match.cfg: lists no views"), std::string::npos) << log;
  fs::remove(config);
  fs::create_directories(config);
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 1) << log;
  EXPECT_NE(log.find("patch-match.cfg: is a folder, not a file"), std::string::npos) << log;
  fs::remove_all(config);
  WriteFileBytes(config, original);
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --first_view 30", &log), 1) << log;
  EXPECT_NE(log.find("the options select no views (5 entries, --first_view 30"), std::string::npos) << log;
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PhotometricFilter.min_confidence 2", &log), 1) << log;
  EXPECT_NE(log.find("min_confidence values must be in [0, 1]"), std::string::npos) << log;
  EXPECT_EQ(CountMapFiles(workspace_path), 0u);
  // One source a view and two required to agree: the filter can keep nothing, and the run says so.
  std::string one_source;
  for (const View& view : workspace.views()) one_source += view.name + "\n__auto__, 1\n";
  WriteFileBytes(config, one_source);
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --GeometricFilter.min_num_consistent 2", &log), 2)
      << log;
  EXPECT_NE(log.find("0 depths kept (nothing to fuse)"), std::string::npos) << log;
}

TEST_F(StereoCommand, AcceptsEveryOptionOfColmapsPatchMatchStereo) {
  // COLMAP 3.8's options with their defaults (src/mvs/patch_match.h), but for the two filters, which act here
  // and would leave random weights' maps empty; the list is checked against the
  // names in the installed COLMAP binary, since `colmap patch_match_stereo --help` needs CUDA to print.
  const std::map<std::string, std::string> colmap_defaults = {{"max_image_size", "-1"},
                                                              {"gpu_index", "-1"},
                                                              {"depth_min", "-1"},
                                                              {"depth_max", "-1"},
                                                              {"window_radius", "5"},
                                                              {"window_step", "1"},
                                                              {"sigma_spatial", "-1"},
                                                              {"sigma_color", "0.2"},
                                                              {"num_samples", "15"},
                                                              {"ncc_sigma", "0.6"},
                                                              {"min_triangulation_angle", "1"},
                                                              {"incident_angle_sigma", "0.9"},
                                                              {"num_iterations", "5"},
                                                              {"geom_consistency", "1"},
                                                              {"geom_consistency_regularizer", "0.3"},
                                                              {"geom_consistency_max_cost", "3"},
                                                              {"filter", "0"},
                                                              {"filter_min_ncc", "0.1"},
                                                              {"filter_min_triangulation_angle", "3"},
                                                              {"filter_min_num_consistent", "1"},
                                                              {"filter_geom_consistency_max_cost", "1"},
                                                              {"cache_size", "32"},
                                                              {"allow_missing_files", "0"},
                                                              {"write_consistency_graph", "0"}};
  std::string colmap_path;
  ASSERT_EQ(RunShell("command -v colmap", &colmap_path), 0);
  colmap_path.erase(colmap_path.find_last_not_of("\n") + 1);
  const std::string binary = ReadFileBytes(colmap_path);
  std::set<std::string> in_binary;
  const std::regex option("PatchMatchStereo\\.([a-z_]+)");
  for (auto it = std::sregex_iterator(binary.begin(), binary.end(), option); it != std::sregex_iterator(); ++it) {
    in_binary.insert((*it)[1].str());
  }
  std::set<std::string> listed;
  for (const auto& [name, value] : colmap_defaults) listed.insert(name);
  EXPECT_EQ(in_binary, listed) << "COLMAP's option list differs from the one this test knows";

  const std::string workspace_path = CopyWorkspace("colmap_options");
  std::string command = SmallCommand(workspace_path, weights_);
  for (const auto& name : in_binary) command += " --PatchMatchStereo." + name + " " + colmap_defaults.at(name);
  std::string log;
  EXPECT_EQ(RunShell(command, &log), 0) << log;
  size_t notes = 0;
  for (size_t at = log.find("has no effect here"); at != std::string::npos;
       at = log.find("has no effect here", at + 1)) {
    ++notes;
  }
  EXPECT_EQ(notes, StereoCommandOptions::ColmapOnlyOptionNames().size()) << log;
  EXPECT_NE(log.find("--PatchMatchStereo.window_radius 5 has no effect here"), std::string::npos) << log;
  EXPECT_EQ(ReadFusionConfig(workspace_path + "/stereo/fusion.cfg").size(), 5u);
}

TEST_F(StereoCommand, ALaterRunRemovesTemporariesOfAKilledOne) {
  const std::string workspace_path = CopyWorkspace("stale_temporaries");
  const Workspace workspace(workspace_path);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);  // a writer that is gone
  const std::string stale =
      workspace.DepthMapPath(workspace.view(1).name, "photometric") + ".tmp." + std::to_string(child) + ".4";
  WriteFileBytes(stale, "half a map");
  const StereoReport report = RunStereo(SmallStereo(workspace_path, weights_));
  EXPECT_EQ(report.num_removed_temporaries, 1u);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(CountTemporaryFiles(workspace_path), 0);
}

TEST_F(StereoCommand, MessagesNameTheRealProblemAndTheRealOption) {
  const std::string workspace_path = CopyWorkspace("messages");
  std::string log;
  WriteFileBytes(*root_ / "a_file", "not a workspace");
  EXPECT_EQ(RunShell(SmallCommand(*root_ / "a_file", weights_), &log), 1) << log;
  EXPECT_NE(log.find("a_file: is a file, not a workspace folder"), std::string::npos) << log;
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PatchMatchStereo.max_image_size 10", &log), 1);
  EXPECT_NE(log.find("--PatchMatchStereo.max_image_size must be"), std::string::npos) << log;
  for (const char* threads : {"0", "-7"}) {
    log.clear();
    EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --GeometricFilter.num_threads " + threads, &log), 1)
        << log;
    EXPECT_NE(log.find("num_threads must be -1 (all cores) or >= 1"), std::string::npos) << log;
  }
  for (const char* shares : {"0.01,x", "0.6", "0.01,"}) {
    log.clear();
    EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) +
                           " --PatchMatchStereo.sweep_candidate_extra_window_shares " + shares,
                       &log),
              1)
        << log;
    EXPECT_NE(log.find("--PatchMatchStereo.sweep_candidate_extra_window_shares"), std::string::npos) << log;
  }
  for (const auto& [option, expected] : std::vector<std::pair<std::string, std::string>>{
           {"--PlaneSweep.semi_global_num_paths 6", "--PlaneSweep.semi_global_num_paths must be 4 or 8"},
           {"--PlaneSweep.semi_global_large_penalty 0.01",
            "--PlaneSweep.semi_global_large_penalty must be >= small_penalty"}}) {
    log.clear();
    EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PlaneSweep.semi_global 1 " + option, &log), 1)
        << log;
    EXPECT_NE(log.find(expected), std::string::npos) << log;
  }
  // A byte-order mark before the first name (Windows editors) is read through; one inside the file is shown.
  const Workspace workspace(workspace_path);
  WriteFileBytes(workspace.PatchMatchConfigPath(), "\xEF\xBB\xBF" + workspace.view(0).name +
                                                       "\n__auto__, 2\n\xEF\xBB\xBF" + workspace.view(1).name +
                                                       "\n__auto__, 2\n");
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 1) << log;
  EXPECT_NE(log.find("'\\xEF\\xBB\\xBF" + workspace.view(1).name + "'"), std::string::npos) << log;
  EXPECT_EQ(log.find(workspace.view(0).name + "' is not"), std::string::npos) << log;
}

// Geometric maps made with other filter options are not "up to date": the run re-filters and says why, either way
// round (the filter command's options, then patch_match_stereo's; patch_match_stereo's own other options).
TEST_F(StereoCommand, MapsFilteredWithOtherOptionsAreRefiltered) {
  const std::string workspace_path = CopyWorkspace("refilter");
  std::string log;
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  log.clear();
  ASSERT_EQ(RunShell(kBinary + " geometric_filter --workspace_path " + workspace_path +
                         " --GeometricFilter.min_num_consistent 3",
                     &log),
            0)
      << log;
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  EXPECT_NE(log.find("Re-filtering: the maps were filtered with other options: min_num_consistent 3 -> 1"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("are up to date"), std::string::npos) << log;
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  EXPECT_NE(log.find("Geometric maps of all 5 views are up to date"), std::string::npos) << log;
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PatchMatchStereo.filter_min_num_consistent 3", &log),
            0)
      << log;
  EXPECT_NE(log.find("min_num_consistent 1 -> 3"), std::string::npos) << log;
}

// Each view's record says what made its maps: a run with other settings recomputes them and says which differ;
// the same settings skip them; a view without a record (a killed run, an older version) is recomputed.
TEST_F(StereoCommand, MapsMadeWithOtherSettingsAreRecomputedAndTheLogSaysWhy) {
  const std::string workspace_path = CopyWorkspace("provenance");
  const Workspace workspace(workspace_path);
  const std::string name = workspace.view(0).name;
  std::string log;
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  const std::string record = ReadFileBytes(MapRecordPath(workspace, name));
  EXPECT_NE(record.find("method=point_mvsnet\n"), std::string::npos) << record;
  EXPECT_NE(record.find("weights_sha256="), std::string::npos) << record;
  EXPECT_NE(record.find("image_size=128x96\n"), std::string::npos) << record;
  // The sweep candidates' own planes (not the network's 16).
  EXPECT_NE(record.find("plane_sweep.num_planes=48\n"), std::string::npos) << record;
  log.clear();
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  EXPECT_EQ(log.find("Recomputing"), std::string::npos) << log;
  EXPECT_NE(log.find("Skipped: its maps exist"), std::string::npos) << log;
  log.clear();
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PatchMatchStereo.max_image_size 64", &log), 0) << log;
  EXPECT_NE(log.find("Recomputing: its maps were made with other settings: image_size 128x96 -> 64x48, "
                     "max_image_size -1 -> 64"),
            std::string::npos)
      << log;
  EXPECT_EQ(ReadMatFile(workspace.DepthMapPath(name, "photometric"), 1).width(), 64);
  log.clear();
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PatchMatchStereo.max_image_size 64"
                                                              " --PhotometricRefinement.rounds 1",
                     &log),
            0)
      << log;
  EXPECT_NE(log.find("refinement.rounds 2 -> 1"), std::string::npos) << log;
  fs::remove(MapRecordPath(workspace, name));
  log.clear();
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PatchMatchStereo.max_image_size 64"
                                                              " --PhotometricRefinement.rounds 1",
                     &log),
            0)
      << log;
  EXPECT_NE(log.find("Recomputing: " + MapRecordPath(workspace, name) + ": missing (what made the maps is unknown)"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("Processing view 2 / 5 for " + workspace.view(1).name + "\n  Sources"), std::string::npos)
      << "only the view without a record is recomputed\n"
      << log;
}

// The network and the sweeps may work below the maps' size: the maps stay at the maps' size (the sweeps' candidates
// upsampled as the network's maps are), the record says at what size each stage worked, and a working resolution
// that does not reduce this view (its floor, 320 px, is above the view's 128) leaves the record, so the maps, as they
// were.
TEST_F(StereoCommand, StagesWorkingBelowTheMapsSizeWriteFullSizeMapsAndRecordTheirSize) {
  const std::string workspace_path = CopyWorkspace("working_sizes");
  const Workspace workspace(workspace_path);
  const std::string name = workspace.view(0).name;
  std::string log;
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  const std::map<std::string, std::string> full_size = MapBytes(workspace_path);
  const std::string full_record = ReadFileBytes(MapRecordPath(workspace, name));
  EXPECT_EQ(full_record.find("working_size"), std::string::npos) << full_record;
  log.clear();
  ASSERT_EQ(
      RunShell(SmallCommand(workspace_path, weights_) + " --PointMVSNet.working_scale 1 --PlaneSweep.working_scale 0.5",
               &log),
      0)
      << log;
  EXPECT_NE(log.find("Skipped: its maps exist"), std::string::npos) << log;
  EXPECT_EQ(log.find("Recomputing"), std::string::npos) << log;
  log.clear();
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_) +
                         " --PointMVSNet.working_scale 0.5 --PointMVSNet.working_min_image_size 64"
                         " --PlaneSweep.working_scale 0.5 --PlaneSweep.working_min_image_size 64",
                     &log),
            0)
      << log;
  EXPECT_NE(log.find("Recomputing: its maps were made with other settings: network_working_size (none) -> 64x48, "
                     "plane_sweep.working_size (none) -> 64x48"),
            std::string::npos)
      << log;
  const std::string record = ReadFileBytes(MapRecordPath(workspace, name));
  EXPECT_NE(record.find("image_size=128x96\n"), std::string::npos) << record;
  EXPECT_NE(record.find("network_working_size=64x48\n"), std::string::npos) << record;
  EXPECT_NE(record.find("plane_sweep.working_size=64x48\n"), std::string::npos) << record;
  for (const std::string& kind : {std::string("photometric"), std::string("sweep"), std::string("sweep_2")}) {
    const MatFile map = ReadMatFile(workspace.DepthMapPath(name, kind), 1);
    EXPECT_EQ(map.width(), 128) << kind;
    EXPECT_EQ(map.height(), 96) << kind;
  }
  const std::string sweep_path = fs::relative(workspace.DepthMapPath(name, "sweep"), workspace_path).string();
  EXPECT_NE(MapBytes(workspace_path).at(sweep_path), full_size.at(sweep_path)) << "the sweep worked at 64x48";
  EXPECT_TRUE(fs::exists(workspace.DepthMapPath(name, "geometric")));
}

// Maps of import_depth_maps are kept by a later patch_match_stereo (they have no confidence map), and the stale
// confidence and candidate maps of an earlier run are removed on import, or the filter would read them.
TEST_F(StereoCommand, ImportedMapsAreKeptAndReplaceWhatWasThere) {
  const std::string workspace_path = CopyWorkspace("imported");
  const Workspace workspace(workspace_path);
  std::string log;
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  const std::string name = workspace.view(0).name;
  ASSERT_TRUE(fs::exists(workspace.DepthMapPath(name, "sweep")));
  const std::string input = workspace_path + "/imported_depth";
  fs::create_directories(input);
  fs::copy_file(workspace_path + "/gt/depth_maps/" + name + ".bin", input + "/" + name + ".bin");
  log.clear();
  ASSERT_EQ(
      RunShell(kBinary + " import_depth_maps --workspace_path " + workspace_path + " --input_path " + input, &log), 0)
      << log;
  EXPECT_FALSE(fs::exists(workspace.DepthMapPath(name, "sweep")));
  EXPECT_FALSE(fs::exists(workspace.ConfidenceMapPath(name)));
  const std::string imported = ReadFileBytes(workspace.DepthMapPath(name, "photometric"));
  log.clear();
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --image_names " + name, &log), 0) << log;
  EXPECT_NE(log.find("Skipped: its maps were imported"), std::string::npos) << log;
  EXPECT_EQ(ReadFileBytes(workspace.DepthMapPath(name, "photometric")), imported);
  log.clear();
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --image_names " + name + " --overwrite 1", &log), 0)
      << log;
  EXPECT_NE(ReadFileBytes(workspace.DepthMapPath(name, "photometric")), imported);
}

// Shards run with other options would leave maps of two sizes side by side: the completing run refuses to filter.
TEST_F(StereoCommand, ShardsMadeWithDifferentSettingsAreNotFilteredTogether) {
  const std::string workspace_path = CopyWorkspace("mixed_shards");
  const Workspace workspace(workspace_path);
  std::string log;
  ASSERT_EQ(
      RunShell(SmallCommand(workspace_path, weights_) + " --shard 0/2 --PatchMatchStereo.max_image_size 64", &log), 0)
      << log;
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --shard 1/2", &log), 2) << log;
  EXPECT_NE(log.find("were made with different settings (max_image_size 64 -> -1)"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(workspace.FusionConfigPath())) << log;
}

// A view whose confidence map was deleted is recomputed, and the log names the file and why.
TEST_F(StereoCommand, AMissingConfidenceMapIsNamedWhenItsViewIsRecomputed) {
  const std::string workspace_path = CopyWorkspace("no_confidence");
  std::string log;
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  const Workspace workspace(workspace_path);
  const std::string confidence = workspace.ConfidenceMapPath(workspace.view(1).name);
  fs::remove(confidence);
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  EXPECT_NE(log.find("Recomputing: " + confidence + ": missing"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(confidence));
}

// A zero-byte image fails the views that need it. Whichever shard runs last still completes the workspace: the
// failures are recorded, so it filters the others, writes fusion.cfg, names the failed views and exits 2.
TEST_F(StereoCommand, FailedViewsDoNotHoldShardsUp) {
  for (const std::string order : {"01", "10"}) {
    const std::string workspace_path = CopyWorkspace("zero_byte_" + order);
    const Workspace workspace(workspace_path);
    WriteFileBytes(workspace.view(2).image_path, "");
    std::string first_log, last_log;
    EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --shard " + order[0] + "/2", &first_log), 2)
        << first_log;
    EXPECT_FALSE(fs::exists(workspace.FusionConfigPath())) << first_log;
    EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --shard " + order[1] + "/2", &last_log), 2)
        << last_log;
    ASSERT_TRUE(fs::exists(workspace.FusionConfigPath())) << order << "\n" << last_log;
    EXPECT_EQ(last_log.find("or one is computing them"), std::string::npos) << last_log;
    EXPECT_NE(last_log.find("no maps: " + workspace.view(2).name + ": failed: "), std::string::npos) << last_log;
    const std::vector<std::string> fused = ReadFusionConfig(workspace.FusionConfigPath());
    EXPECT_FALSE(fused.empty());
    EXPECT_EQ(std::count(fused.begin(), fused.end(), workspace.view(2).name), 0);
  }
}

// With allow_missing_files an unreadable image is a missing one: its view is skipped and the views that had it as a
// source take the next best one, as COLMAP's option promises; none fails.
TEST_F(StereoCommand, AnUnreadableImageIsReplacedByTheNextBestSourceWhenMissingFilesAreAllowed) {
  const std::string workspace_path = CopyWorkspace("zero_byte_allowed");
  const Workspace workspace(workspace_path);
  const std::string broken = workspace.view(2).name;
  WriteFileBytes(workspace.view(2).image_path, "");
  std::string log;
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PatchMatchStereo.allow_missing_files 1", &log), 0)
      << log;
  EXPECT_EQ(log.find("FAILED"), std::string::npos) << log;
  EXPECT_NE(log.find("skipped: " + broken + ": "), std::string::npos) << log;
  size_t num_views_with_sources = 0;
  for (size_t pos = 0; (pos = log.find("  Sources: ", pos)) != std::string::npos; ++pos) {
    const std::string line = log.substr(pos, log.find('\n', pos) - pos);
    EXPECT_EQ(line.find(broken), std::string::npos) << line;
    EXPECT_NE(line.find(", "), std::string::npos) << line;  // still two sources
    ++num_views_with_sources;
  }
  EXPECT_EQ(num_views_with_sources, workspace.views().size() - 1);
  const std::vector<std::string> fused = ReadFusionConfig(workspace.FusionConfigPath());
  EXPECT_EQ(fused.size(), workspace.views().size() - 1);
  EXPECT_EQ(std::count(fused.begin(), fused.end(), broken), 0);
}

// More shards than views (a Slurm array larger than the workspace): the empty shards exit 0 and say so.
TEST_F(StereoCommand, AShardWithoutViewsIsANormalTask) {
  const std::string workspace_path = CopyWorkspace("empty_shard");
  std::string log;
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --shard 7/8", &log), 0) << log;
  EXPECT_NE(log.find("Shard 7/8 has no views (5 selected in all): nothing to do"), std::string::npos) << log;
  EXPECT_EQ(CountMapFiles(workspace_path), 0u);
}

// Options far from the machine or the scene are said: more threads than cores (used as the cores instead:
// oversubscription only slowed runs), a depth range that holds none of the view's sparse points.
TEST_F(StereoCommand, OptionsFarFromTheMachineOrTheSceneAreSaid) {
  const std::string workspace_path = CopyWorkspace("far_options");
  std::string log;
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PointMVSNet.num_threads 1000 --image_names " +
                         Workspace(workspace_path).view(0).name +
                         " --PatchMatchStereo.depth_min 1000 --PatchMatchStereo.depth_max 20000",
                     &log),
            0)
      << log;
  EXPECT_NE(log.find("--PointMVSNet.num_threads 1000 is more than the " +
                     std::to_string(std::thread::hardware_concurrency()) + " cores here"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("WARNING: the range holds none of the view's"), std::string::npos) << log;
}

// A million planes would run for minutes into the OOM killer. The estimate refuses it before any work,
// with the estimate and the machine's memory; a view the machine can hold is not refused.
TEST_F(StereoCommand, AViewThatCannotFitInMemoryIsRefusedBeforeAnyWork) {
  const std::string workspace_path = CopyWorkspace("memory");
  const std::string view = Workspace(workspace_path).view(0).name;
  std::string log;
  const auto start = std::chrono::steady_clock::now();
  const auto with_planes = [&](int planes) {
    return kBinary + " patch_match_stereo --workspace_path " + workspace_path + " --PointMVSNet.weights_path " +
           weights_ + " --PointMVSNet.num_iterations 2 --PointMVSNet.num_source_views 2 --image_names " + view +
           " --PointMVSNet.num_depth_planes " + std::to_string(planes);
  };
  EXPECT_EQ(RunShell(with_planes(1000000), &log), 1) << log;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 60.0);
  EXPECT_NE(log.find(view + " ("), std::string::npos) << log;
  EXPECT_NE(log.find("1000000 planes) needs about"), std::string::npos) << log;
  EXPECT_NE(log.find("GB (estimated), more than this machine can give"), std::string::npos) << log;
  EXPECT_NE(log.find("--PointMVSNet.num_depth_planes"), std::string::npos) << log;
  EXPECT_EQ(log.find("Processing view"), std::string::npos) << log;
  EXPECT_EQ(CountMapFiles(workspace_path), 0u);
  // Under an address-space limit (ulimit -v) the limit is what counts, and the message says so.
  EXPECT_EQ(RunShell("ulimit -v 1500000 && " + with_planes(16384), &log), 1) << log;
  EXPECT_NE(log.find("of address space left under its limit (ulimit -v)"), std::string::npos) << log;
  // Past the check, an allocation that fails is one line naming the view, without LibTorch's backtrace.
  EXPECT_EQ(RunShell("ulimit -v 1500000 && " + with_planes(16384) +
                         " --PatchMatchStereo.check_memory 0 --PointMVSNet.adapt_statistics 0",
                     &log),
            2)
      << log;
  EXPECT_NE(log.find("failed: " + view + ": out of memory in the network"), std::string::npos) << log;
  EXPECT_EQ(log.find("frame #"), std::string::npos) << log;
}

// Words the parser would drop, prefixes it would complete, a folder given as the weights: each exits 1 before
// any map is written, with a message naming the word, the nearest option or the folder.
TEST_F(StereoCommand, IgnoredArgumentsPrefixesAndFoldersAreRefused) {
  const std::string workspace_path = CopyWorkspace("arguments");
  const Workspace workspace(workspace_path);
  const std::string first = workspace.view(0).name, second = workspace.view(1).name;
  std::string log;
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --image_names " + first + " " + second, &log), 1);
  EXPECT_NE(log.find("unexpected argument '" + second + "'"), std::string::npos) << log;
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " stray", &log), 1);
  EXPECT_NE(log.find("unexpected argument 'stray'"), std::string::npos) << log;
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --PointMVSNet.num_thread 2", &log), 1);
  EXPECT_NE(log.find("unknown option --PointMVSNet.num_thread (did you mean --PointMVSNet.num_threads?)"),
            std::string::npos)
      << log;
  log.clear();
  const std::string folder = *root_ / "weights_folder";
  fs::create_directories(folder);
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, folder), &log), 1);
  EXPECT_NE(log.find(folder + ": is a folder, not a weights file"), std::string::npos) << log;
  EXPECT_EQ(log.find("basic_filebuf"), std::string::npos) << log;
  EXPECT_EQ(CountMapFiles(workspace_path), 0u);
}

}  // namespace
}  // namespace mvs
