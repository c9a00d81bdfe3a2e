// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/workspace.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <filesystem>
#include <random>

namespace mvs {
namespace {

namespace fs = std::filesystem;

// A minimal dense workspace: 3 PINHOLE views, 2 points, placeholder image files.
SparseModel MakeWorkspace(const std::string& root) {
  SparseModel model;
  const Camera camera = Camera::Pinhole(1, 64, 48, 50, 51, 32, 24);
  model.cameras[1] = camera;
  for (uint32_t id = 1; id <= 3; ++id) {
    Image image;
    image.image_id = id;
    image.camera_id = 1;
    image.name = "view" + std::to_string(id) + ".png";
    image.SetPose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.1 * id, 0, 0));
    image.points2D = {{1, 2}, {3, 4}, {5, 6}};
    image.point3D_ids = {1, 2, 1};  // point 1 observed twice: listed once in the view
    model.images[id] = image;
    WriteFileBytes(root + "/images/" + image.name, "not decoded here");
  }
  for (uint64_t id = 1; id <= 2; ++id) {
    Point3D point;
    point.point3D_id = id;
    point.xyz = Eigen::Vector3d(0, 0, 2.0 * id);
    point.track = {{1, 0}, {2, 0}, {3, 1}};
    model.points3D[id] = point;
  }
  WriteSparseModelBinary(model, root + "/sparse");
  return model;
}

TEST(Workspace, ViewsCarryGeometryAndPaths) {
  TempDir dir;
  MakeWorkspace(dir.path());
  const Workspace workspace(dir.path());
  ASSERT_EQ(workspace.views().size(), 3u);
  const View& view = workspace.view(workspace.ViewIndex("view2.png"));
  EXPECT_EQ(view.width, 64);
  EXPECT_EQ(view.height, 48);
  EXPECT_DOUBLE_EQ(view.K(0, 0), 50);
  EXPECT_DOUBLE_EQ(view.K(1, 1), 51);
  EXPECT_DOUBLE_EQ(view.K(0, 2), 32);
  EXPECT_TRUE(view.Center().isApprox(Eigen::Vector3d(0.2, 0, 0)));
  EXPECT_EQ(view.point3D_ids, (std::vector<uint64_t>{1, 2}));
  EXPECT_EQ(view.image_path, (fs::path(dir.path()) / "images" / "view2.png").string());
  // P projects a world point as K (R X + t).
  const Eigen::Vector3d x = view.P() * Eigen::Vector4d(0.2, 0, 2, 1);
  EXPECT_NEAR(x.x() / x.z(), 32, 1e-12);
  EXPECT_EQ(workspace.DepthMapPath("a/b.png", "geometric"),
            (fs::path(dir.path()) / "stereo/depth_maps/a/b.png.geometric.bin").string());
  EXPECT_EQ(workspace.ConfidenceMapPath("x.png"), (fs::path(dir.path()) / "stereo/confidence_maps/x.png.bin").string());
}

TEST(Workspace, ReadsTextModelsToo) {
  TempDir dir;
  const SparseModel model = MakeWorkspace(dir.path());
  fs::remove_all(dir / "sparse");
  WriteSparseModelText(model, dir / "sparse");
  EXPECT_EQ(Workspace(dir.path()).views().size(), 3u);
}

TEST(Workspace, MissingSparseFolder) {
  TempDir dir;
  const std::string error = ErrorOf([&] { Workspace workspace(dir.path()); });
  EXPECT_NE(error.find("missing sparse/ folder"), std::string::npos) << error;
  EXPECT_NE(ErrorOf([&] { Workspace workspace(dir / "nothing"); }).find("workspace folder does not exist"),
            std::string::npos);
}

TEST(Workspace, NonPinholeCameraAsksForUndistortion) {
  TempDir dir;
  SparseModel model = MakeWorkspace(dir.path());
  model.cameras[1].model = CameraModel::kSimpleRadial;
  model.cameras[1].params = {50, 32, 24, 0.01};
  WriteSparseModelBinary(model, dir / "sparse");
  const std::string error = ErrorOf([&] { Workspace workspace(dir.path()); });
  EXPECT_NE(error.find("SIMPLE_RADIAL"), std::string::npos) << error;
  EXPECT_NE(error.find("colmap image_undistorter"), std::string::npos) << error;
}

TEST(Workspace, MissingImageNamesTheFile) {
  TempDir dir;
  MakeWorkspace(dir.path());
  fs::remove(dir / "images/view3.png");
  const std::string error = ErrorOf([&] { Workspace workspace(dir.path()); });
  EXPECT_NE(error.find("view3.png"), std::string::npos) << error;
  EXPECT_NE(error.find("missing on disk"), std::string::npos) << error;
  EXPECT_NO_THROW(Workspace(dir.path(), /*check_images=*/false));
}

TEST(PatchMatchConfig, ParsesAllForms) {
  TempDir dir;
  WriteFileBytes(dir / "patch-match.cfg",
                 "# comment\nview1.png\n__auto__, 5\n\nview2.png\n__all__\nview3.png\nview2.png, view1.png\n");
  const auto entries = ReadPatchMatchConfig(dir / "patch-match.cfg");
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[0].kind, PatchMatchEntry::Kind::kAuto);
  EXPECT_EQ(entries[0].auto_count, 5);
  EXPECT_EQ(entries[1].kind, PatchMatchEntry::Kind::kAll);
  EXPECT_EQ(entries[2].kind, PatchMatchEntry::Kind::kExplicit);
  EXPECT_EQ(entries[2].source_names, (std::vector<std::string>{"view2.png", "view1.png"}));
  // Writing and reading back gives the same entries.
  WritePatchMatchConfig(dir / "copy.cfg", entries);
  const auto copy = ReadPatchMatchConfig(dir / "copy.cfg");
  ASSERT_EQ(copy.size(), 3u);
  EXPECT_EQ(copy[2].source_names, entries[2].source_names);
  EXPECT_EQ(copy[0].auto_count, 5);
}

TEST(PatchMatchConfig, EmptySourceItemsAreSkippedAsColmapDoes) {
  TempDir dir;
  WriteFileBytes(dir / "patch-match.cfg", "view1.png\nview2.png,, \tview3.png ,\n");
  const auto entries = ReadPatchMatchConfig(dir / "patch-match.cfg");
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].source_names, (std::vector<std::string>{"view2.png", "view3.png"}));
}

TEST(PatchMatchConfig, MalformedLinesNameFileAndLine) {
  TempDir dir;
  WriteFileBytes(dir / "a.cfg", "view1.png\n__auto__, many\n");
  EXPECT_NE(ErrorOf([&] { ReadPatchMatchConfig(dir / "a.cfg"); }).find("a.cfg: line 2"), std::string::npos);
  WriteFileBytes(dir / "b.cfg", "view1.png\n__auto__, 3\nview2.png\n");
  EXPECT_NE(ErrorOf([&] { ReadPatchMatchConfig(dir / "b.cfg"); }).find("line 3: reference image 'view2.png' has no"),
            std::string::npos);
}

TEST(PatchMatchConfig, UnknownImagesAreErrors) {
  TempDir dir;
  MakeWorkspace(dir.path());
  const Workspace workspace(dir.path());
  // No file: every view gets COLMAP's default.
  auto entries = workspace.ReadPatchMatchEntries();
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[0].kind, PatchMatchEntry::Kind::kAuto);
  EXPECT_EQ(entries[0].auto_count, 20);

  WriteFileBytes(workspace.PatchMatchConfigPath(), "view1.png\nview2.png, ghost.png\n");
  std::string error = ErrorOf([&] { workspace.ReadPatchMatchEntries(); });
  EXPECT_NE(error.find("patch-match.cfg"), std::string::npos) << error;
  EXPECT_NE(error.find("'ghost.png'"), std::string::npos) << error;
  WriteFileBytes(workspace.PatchMatchConfigPath(), "nope.png\n__auto__, 2\n");
  error = ErrorOf([&] { workspace.ReadPatchMatchEntries(); });
  EXPECT_NE(error.find("reference image 'nope.png' is not in the sparse model"), std::string::npos) << error;
}

TEST(PatchMatchConfig, AByteOrderMarkIsNotPartOfTheFirstName) {
  TempDir dir;
  MakeWorkspace(dir.path());
  const Workspace workspace(dir.path());
  WriteFileBytes(workspace.PatchMatchConfigPath(), "\xEF\xBB\xBFview1.png\n__auto__, 2\n");
  const auto entries = workspace.ReadPatchMatchEntries();
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].reference, "view1.png");
}

TEST(PatchMatchConfig, InvisibleBytesInANameAreShownInTheError) {
  TempDir dir;
  MakeWorkspace(dir.path());
  const Workspace workspace(dir.path());
  // A byte-order mark in the middle of the file (two files concatenated) stays in the name, visibly.
  WriteFileBytes(workspace.PatchMatchConfigPath(), "view1.png\n__auto__, 2\n\xEF\xBB\xBFview2.png\n__auto__, 2\n");
  const std::string error = ErrorOf([&] { workspace.ReadPatchMatchEntries(); });
  EXPECT_NE(error.find("'\\xEF\\xBB\\xBFview2.png'"), std::string::npos) << error;
  EXPECT_EQ(QuotedName("a\tb\x7F"), "'a\\x09b\\x7F'");
  EXPECT_EQ(QuotedName("plain name.png"), "'plain name.png'");
}

TEST(PatchMatchConfig, AnEmptyFileOrAFolderOfThatNameIsAnError) {
  TempDir dir;
  MakeWorkspace(dir.path());
  const Workspace workspace(dir.path());
  WriteFileBytes(workspace.PatchMatchConfigPath(), "# only a comment\n\n");
  std::string error = ErrorOf([&] { workspace.ReadPatchMatchEntries(); });
  EXPECT_NE(error.find("patch-match.cfg: lists no views"), std::string::npos) << error;
  fs::remove(workspace.PatchMatchConfigPath());
  fs::create_directories(workspace.PatchMatchConfigPath());
  error = ErrorOf([&] { workspace.ReadPatchMatchEntries(); });
  EXPECT_NE(error.find("patch-match.cfg: is a folder, not a file"), std::string::npos) << error;
}

// Damaged files (random bytes inserted, lines cut, joined or repeated, the file truncated): every one is read or
// rejected with an error that names the file, and whatever is read names only images of the model.
TEST(PatchMatchConfig, DamagedFilesAreReadOrRejectedNamingTheFile) {
  TempDir dir;
  MakeWorkspace(dir.path());
  const Workspace workspace(dir.path());
  const std::string valid = "view1.png\n__auto__, 5\nview2.png\n__all__\nview3.png\nview2.png, view1.png\n";
  const std::string alphabet = std::string("_,# \t\r\n0123456789-+.eauoltview.png\xEF\xBB\xBF\x7F") + '\0';
  std::mt19937 random(11);
  int read = 0, rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = valid;
    const int edits = 1 + static_cast<int>(random() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = random() % (text.size() + 1);
      switch (random() % 5) {
        case 0:
          text.insert(at, 1, alphabet[random() % alphabet.size()]);
          break;
        case 1:
          text.erase(at, random() % 6);
          break;
        case 2:
          text.insert(at, std::to_string(random()) + std::to_string(random()));
          break;  // huge counts
        case 3:
          if (!text.empty()) text.insert(at, text.substr(random() % text.size(), random() % 20));
          break;
        case 4:
          text.resize(at);
          break;
      }
    }
    WriteFileBytes(workspace.PatchMatchConfigPath(), text);
    try {
      for (const PatchMatchEntry& entry : workspace.ReadPatchMatchEntries()) {
        EXPECT_TRUE(workspace.HasView(entry.reference)) << QuotedName(text);
        for (const std::string& source : entry.source_names) EXPECT_TRUE(workspace.HasView(source)) << QuotedName(text);
        if (entry.kind == PatchMatchEntry::Kind::kAuto) EXPECT_GE(entry.auto_count, 1) << QuotedName(text);
      }
      ++read;
    } catch (const std::runtime_error& error) {
      ASSERT_NE(std::string(error.what()).find("patch-match.cfg"), std::string::npos)
          << error.what() << " for " << QuotedName(text);
      ++rejected;
    }
  }
  EXPECT_GT(read, 50);  // both outcomes were exercised (81 and 2919 with this seed)
  EXPECT_GT(rejected, 100);
}

TEST(Workspace, APathThatIsAFileIsNamedAsSuch) {
  TempDir dir;
  WriteFileBytes(dir / "workspace", "a file");
  const std::string error = ErrorOf([&] { Workspace workspace(dir / "workspace"); });
  EXPECT_NE(error.find("is a file, not a workspace folder"), std::string::npos) << error;
}

TEST(AtomicWrite, StaleTemporariesOfDeadWritersAreRemovedLiveOnesKept) {
  TempDir dir;
  WriteFileAtomically(dir / "maps/a.bin", "map");
  EXPECT_EQ(CountTemporaryFiles(dir.path()), 0);
  // A writer that has exited: its pid is gone.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  const std::string dead = dir / ("maps/a.bin.tmp." + std::to_string(child) + ".0." + host);
  const std::string dead_old_format = dir / ("maps/sub/b.bin.tmp." + std::to_string(child) + ".3");
  const std::string live = dir / ("maps/c.bin.tmp." + std::to_string(getpid()) + ".7." + host);
  const std::string other_host_fresh = dir / "maps/d.bin.tmp.12.0.some-other-node.cluster";
  const std::string other_host_old = dir / "maps/e.bin.tmp.12.0.some-other-node.cluster";
  const std::string not_ours = dir / "maps/notes.tmp.txt";
  for (const auto& path : {dead, dead_old_format, live, other_host_fresh, other_host_old, not_ours}) {
    WriteFileBytes(path, "partial");
  }
  fs::last_write_time(other_host_old, fs::file_time_type::clock::now() - std::chrono::hours(2));
  EXPECT_EQ(RemoveStaleTemporaryFiles(dir / "maps"), 3u);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(dead_old_format));
  EXPECT_FALSE(fs::exists(other_host_old));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other_host_fresh));
  EXPECT_TRUE(fs::exists(not_ours));
  EXPECT_EQ(ReadFileBytes(dir / "maps/a.bin"), "map");
}

TEST(FusionConfig, RoundTrip) {
  TempDir dir;
  WriteFusionConfig(dir / "stereo/fusion.cfg", {"a.png", "sub/b.png"});
  EXPECT_EQ(ReadFusionConfig(dir / "stereo/fusion.cfg"), (std::vector<std::string>{"a.png", "sub/b.png"}));
}

}  // namespace
}  // namespace mvs
