// SPDX-License-Identifier: BSD-3-Clause
// The commands around patch_match_stereo (dense, fusion, geometric_filter, --version, project files, weights files)
// against what a careless or hostile user does, through the binary as the user runs it: a COLMAP that is not
// there, maps for a few views only, a misspelt candidate type, a folder as the options file, damaged weights.
// Each exits with the documented status, says why and leaves what was there untouched.
#include "colmap_plugin/formats/workspace.h"
#include "tests/e2e/stereo_command_fixture.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace mvs {
namespace {

namespace fs = std::filesystem;

// A failed fusion leaves the previous cloud and its .vis as they were, whether COLMAP is missing or fails.
TEST_F(StereoCommand, AFailedFusionLeavesThePreviousCloud) {
  const std::string workspace_path = CopyWorkspace("failed_fusion");
  std::string log;
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  const std::string cloud = workspace_path + "/fused.ply", vis = cloud + ".vis";
  WriteFileBytes(cloud, "the previous cloud");
  WriteFileBytes(vis, "the previous visibility");
  std::string dense = SmallCommand(workspace_path, weights_);
  dense.replace(dense.find(" patch_match_stereo "), 20, " dense ");
  for (const std::string& command :
       {dense + " --colmap_path /nonexistent/colmap",
        kBinary + " fusion --workspace_path " + workspace_path + " --colmap_path /bin/false"}) {
    log.clear();
    EXPECT_NE(RunShell(command, &log), 0) << command << "\n" << log;
    EXPECT_EQ(ReadFileBytes(cloud), "the previous cloud") << command << "\n" << log;
    EXPECT_EQ(ReadFileBytes(vis), "the previous visibility") << command << "\n" << log;
  }
}

// Maps for 3 of 5 views: fusion and the filter say how many views of patch-match.cfg have maps and exit 2 without
// writing anything, unless the partial result is asked for.
TEST_F(StereoCommand, APartialWorkspaceIsNamedAndRefusedUnlessAskedFor) {
  const std::string workspace_path = CopyWorkspace("partial");
  const Workspace workspace(workspace_path);
  const std::string some = workspace.view(0).name + "," + workspace.view(1).name + "," + workspace.view(2).name;
  std::string log;
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --image_names " + some, &log), 0) << log;
  fs::remove(workspace.FusionConfigPath());
  for (const std::string command : {"fusion", "geometric_filter"}) {
    log.clear();
    EXPECT_EQ(RunShell(kBinary + " " + command + " --workspace_path " + workspace_path, &log), 2) << command << log;
    EXPECT_NE(log.find("3 of 5 views of " + workspace.PatchMatchConfigPath() + " have photometric depth maps"),
              std::string::npos)
        << command << "\n"
        << log;
    EXPECT_FALSE(fs::exists(workspace.FusionConfigPath())) << command;
    EXPECT_FALSE(fs::exists(workspace_path + "/fused.ply")) << command;
  }
  log.clear();
  EXPECT_EQ(RunShell(kBinary + " geometric_filter --workspace_path " + workspace_path + " --allow_partial 1", &log), 0)
      << log;
  EXPECT_EQ(ReadFusionConfig(workspace.FusionConfigPath()).size(), 3u) << log;
}

// A candidate type that no map has is a typo: refused, named, nothing filtered.
TEST_F(StereoCommand, AMisspeltCandidateTypeIsRefused) {
  const std::string workspace_path = CopyWorkspace("misspelt_type");
  const Workspace workspace(workspace_path);
  std::string log;
  ASSERT_EQ(RunShell(SmallCommand(workspace_path, weights_), &log), 0) << log;
  const std::string filtered = ReadFileBytes(workspace.DepthMapPath(workspace.view(0).name, "geometric"));
  log.clear();
  EXPECT_EQ(RunShell(kBinary + " geometric_filter --workspace_path " + workspace_path +
                         " --GeometricFilter.alternative_types sweep,sweep1,swep_2",
                     &log),
            1)
      << log;
  EXPECT_NE(log.find("'sweep1' names no candidate map"), std::string::npos) << log;
  EXPECT_EQ(ReadFileBytes(workspace.DepthMapPath(workspace.view(0).name, "geometric")), filtered);
}

// --project_path given a folder, or a project file with a key that no option has: refused before any work.
TEST_F(StereoCommand, ProjectFilesThatAreFoldersOrHoldUnknownKeysAreRefused) {
  const std::string workspace_path = CopyWorkspace("project_files");
  const std::string folder = *root_ / "project_folder";
  fs::create_directories(folder);
  std::string log;
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --project_path " + folder, &log), 1) << log;
  EXPECT_NE(log.find(folder + ": --project_path names a folder, not a project (.ini) file"), std::string::npos) << log;
  const std::string unknown_key = *root_ / "unknown_key.ini";
  WriteFileBytes(unknown_key, "[PointMVSNet]\nnum_thread=2\n");
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, weights_) + " --project_path " + unknown_key, &log), 1) << log;
  EXPECT_NE(log.find(unknown_key + ": unknown option PointMVSNet.num_thread"), std::string::npos) << log;
  EXPECT_EQ(CountMapFiles(workspace_path), 0u);
}

// --version, as COLMAP users type it: the build, LibTorch and COLMAP it runs with.
TEST_F(StereoCommand, VersionNamesTheBuildAndWhatItRunsWith) {
  std::string log;
  EXPECT_EQ(RunShell(kBinary + " --version", &log), 0) << log;
  EXPECT_EQ(log.rfind("colmap_pointmvsnet ", 0), 0u) << log;
  EXPECT_NE(log.find("\nLibTorch "), std::string::npos) << log;
  EXPECT_NE(log.find("\nCOLMAP: "), std::string::npos) << log;
}

// Four flipped bytes in the middle of the tensors' data: the checksum refuses the file, naming it, before any map.
TEST_F(StereoCommand, AWeightsFileWithFlippedBytesIsRefused) {
  const std::string workspace_path = CopyWorkspace("flipped_weights");
  std::string bytes = ReadFileBytes(weights_);
  for (size_t k = 0; k < 4; ++k) bytes[bytes.size() / 2 + 97 * k] ^= 0x5a;
  const std::string flipped = *root_ / "flipped.weights";
  WriteFileBytes(flipped, bytes);
  std::string log;
  EXPECT_EQ(RunShell(SmallCommand(workspace_path, flipped), &log), 1) << log;
  EXPECT_NE(log.find(flipped), std::string::npos) << log;
  EXPECT_NE(log.find("the file is damaged"), std::string::npos) << log;
  EXPECT_EQ(CountMapFiles(workspace_path), 0u);
}

// A disk that fills up during the run (a file-size limit, so that writes fail with EFBIG as they fail with ENOSPC on a
// full disk): the run fails with a message naming the file, and the next run, with room again, ends with the maps of a
// run that never failed, byte for byte.
TEST_F(StereoCommand, AFullDiskFailsClearlyAndTheNextRunEndsWithTheSameMaps) {
  const std::string reference_path = CopyWorkspace("disk_reference"), full_path = CopyWorkspace("disk_full");
  std::string log;
  ASSERT_EQ(RunShell(SmallCommand(reference_path, weights_), &log), 0) << log;
  log.clear();
  // The first view with room: the adapted weights are written then and reused after.
  ASSERT_EQ(RunShell(SmallCommand(full_path, weights_) + " --image_names " + Workspace(full_path).view(0).name, &log),
            0)
      << log;
  log.clear();
  // 40 blocks of 512 bytes: no 128x96 map (49 KB) fits.
  EXPECT_EQ(RunShell("trap '' XFSZ; ulimit -f 40; " + SmallCommand(full_path, weights_), &log), 2) << log;
  EXPECT_NE(log.find("FAILED: " + full_path + "/stereo/"), std::string::npos) << log;
  EXPECT_NE(log.find(": write failed (disk full?)"), std::string::npos) << log;
  EXPECT_EQ(log.find("terminate called"), std::string::npos) << log;
  log.clear();
  EXPECT_EQ(RunShell(SmallCommand(full_path, weights_), &log), 0) << log;
  EXPECT_EQ(MapBytes(full_path), MapBytes(reference_path));
}

}  // namespace
}  // namespace mvs
