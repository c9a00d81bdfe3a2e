// SPDX-License-Identifier: BSD-3-Clause
// A COLMAP dense workspace (what `colmap image_undistorter --output_type COLMAP` writes):
//   images/<name>, sparse/{cameras,images,points3D}.{bin,txt}, stereo/{patch-match,fusion}.cfg,
//   stereo/{depth_maps,normal_maps,confidence_maps}/<name>.<type>.bin
#pragma once

#include "colmap_plugin/formats/camera.h"
#include "colmap_plugin/formats/sparse_model.h"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace mvs {

// One registered, undistorted view with what dense stereo needs: its camera (at the image's size) and image.
struct View : PinholeCamera {
  uint32_t image_id = 0;
  std::string name;                   // as in the model, may contain sub-folders
  std::string image_path;             // <workspace>/images/<name>
  std::vector<uint64_t> point3D_ids;  // sparse points this view observes (unique)
};

// One entry of stereo/patch-match.cfg: a reference image and how its sources are chosen.
struct PatchMatchEntry {
  std::string reference;
  enum class Kind { kAuto, kAll, kExplicit } kind = Kind::kAuto;
  int auto_count = 20;                    // for "__auto__, N"
  std::vector<std::string> source_names;  // for explicit lists, in the file's order
};

// Parses patch-match.cfg (pairs of lines; blank lines and '#' comments ignored). Errors name the file and
// the line number.
std::vector<PatchMatchEntry> ReadPatchMatchConfig(const std::string& path);
// The same for the file's text; errors name `path`.
std::vector<PatchMatchEntry> ParsePatchMatchConfig(const std::string& text, const std::string& path);
void WritePatchMatchConfig(const std::string& path, const std::vector<PatchMatchEntry>& entries);
// fusion.cfg: one image name a line.
std::vector<std::string> ReadFusionConfig(const std::string& path);
void WriteFusionConfig(const std::string& path, const std::vector<std::string>& names);

class Workspace {
 public:
  // Opens and validates `path`: sparse/ must exist and parse, every camera must be PINHOLE or
  // SIMPLE_PINHOLE (else the error tells the user to run `colmap image_undistorter`), every image file
  // must exist. `check_images` = false skips the last check (tools that only need geometry).
  explicit Workspace(const std::string& path, bool check_images = true);

  const std::string& path() const { return path_; }
  const SparseModel& model() const { return model_; }
  const std::vector<View>& views() const { return views_; }  // ordered by image_id
  const View& view(size_t index) const { return views_.at(index); }
  // Index into views() for an image name; throws naming the name when absent.
  size_t ViewIndex(const std::string& name) const;
  bool HasView(const std::string& name) const;

  std::string StereoPath() const;            // <ws>/stereo
  std::string PatchMatchConfigPath() const;  // <ws>/stereo/patch-match.cfg
  std::string FusionConfigPath() const;      // <ws>/stereo/fusion.cfg
  // <ws>/stereo/depth_maps/<name>.<type>.bin with type "photometric" | "geometric".
  std::string DepthMapPath(const std::string& name, const std::string& type) const;
  std::string NormalMapPath(const std::string& name, const std::string& type) const;
  std::string ConfidenceMapPath(const std::string& name) const;  // stereo/confidence_maps/<name>.bin

  // patch-match.cfg with every reference and explicit source checked against the model (unknown names are
  // errors naming the file). Missing file -> "__auto__, 20" for every view, as COLMAP does; a file that lists
  // nothing, or a folder of that name, is an error.
  std::vector<PatchMatchEntry> ReadPatchMatchEntries() const;

 private:
  std::string path_;
  SparseModel model_;
  std::vector<View> views_;
  std::map<std::string, size_t> index_by_name_;
};

// Creates parent folders, writes `path` through a temporary file (<path>.tmp.<pid>.<n>.<host>) and renames it.
void WriteFileAtomically(const std::string& path, const std::string& bytes);
// Removes, under `folder` (recursively), the temporaries of WriteFileAtomically whose writer is gone: a
// process of this host that no longer runs, or another host's file older than an hour. Returns how many.
size_t RemoveStaleTemporaryFiles(const std::string& folder);
// 'name' in quotes for error messages, with invisible bytes (control characters, a byte-order mark,
// zero-width and no-break spaces) written as \xNN.
std::string QuotedName(const std::string& name);
// The whole file; throws naming `path` when it cannot be read.
std::string ReadFileContents(const std::string& path);

}  // namespace mvs
