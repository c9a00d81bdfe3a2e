// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/research/scratch_workspace.h"

#include <filesystem>
#include <sstream>

namespace mvs {

namespace fs = std::filesystem;

void MakeScratchWorkspace(const std::string& dense, const std::string& workspace) {
  const fs::path from(dense), to(workspace);
  fs::remove_all(to);
  for (const char* folder : {"depth_maps", "normal_maps", "confidence_maps"}) {
    fs::create_directories(to / "stereo" / folder);
  }
  fs::create_directory_symlink(fs::absolute(from / "images"), to / "images");
  fs::create_directory_symlink(fs::absolute(from / "sparse"), to / "sparse");
  fs::copy_file(from / "stereo" / "patch-match.cfg", to / "stereo" / "patch-match.cfg");
  if (fs::exists(from / "stereo" / "fusion.cfg")) {
    fs::copy_file(from / "stereo" / "fusion.cfg", to / "stereo" / "fusion.cfg");
  }
}

std::vector<std::string> OptionWords(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string word; in >> word;) words.push_back(word);
  return words;
}

}  // namespace mvs
