// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/workspace.h"

#include "colmap_plugin/formats/option_values.h"

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mvs {
namespace {

namespace fs = std::filesystem;

std::string Trim(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const size_t last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

constexpr const char* kTemporaryInfix = ".tmp.";

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0) return "";
  return name;
}

// Non-empty, non-comment lines with their 1-based line numbers. A UTF-8 byte-order mark (Windows editors
// write one) is not part of the first name.
// The non-blank, non-comment lines of a config text, trimmed, with their 1-based numbers; a UTF-8 byte-order mark
// at the start is skipped.
std::vector<std::pair<int, std::string>> ConfigLines(const std::string& text) {
  std::istringstream in(text.rfind("\xEF\xBB\xBF", 0) == 0 ? text.substr(3) : text);
  std::vector<std::pair<int, std::string>> lines;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    line = Trim(line);
    if (line.empty() || line[0] == '#') continue;
    lines.emplace_back(number, line);
  }
  return lines;
}

std::string ReadConfigText(const std::string& path) {
  if (fs::is_directory(path)) throw std::runtime_error(path + ": is a folder, not a file");
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(path + ": cannot open file");
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

}  // namespace

std::string ReadFileContents(const std::string& path) {
  // A folder opens as a stream on Linux and fails only on the first read, with a message naming no file.
  if (fs::is_directory(path)) throw std::runtime_error(path + ": is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": read failed");
  return bytes.str();
}

void WriteFileAtomically(const std::string& path, const std::string& bytes) {
  const fs::path target(path);
  if (target.has_parent_path()) {
    std::error_code error;
    fs::create_directories(target.parent_path(), error);
    if (error) {
      throw std::runtime_error(path + ": cannot write: cannot create the folder " + target.parent_path().string() +
                               " (" + error.message() + ")");
    }
  }
  // Unique per process and call, so concurrent writers (shards on one folder) never share a temporary; the
  // pid and host let RemoveStaleTemporaryFiles tell a killed writer's leftovers from a live writer's file.
  static std::atomic<int> counter{0};
  const std::string temporary = path + kTemporaryInfix + std::to_string(::getpid()) + "." +
                                std::to_string(counter.fetch_add(1)) + "." + HostName();
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    if (!file) throw std::runtime_error(path + ": cannot write (cannot create " + temporary + ")");
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    file.flush();
    if (!file) {
      file.close();
      std::remove(temporary.c_str());
      throw std::runtime_error(path + ": write failed (disk full?)");
    }
  }
  std::error_code error;
  fs::rename(temporary, target, error);
  if (error) {
    std::remove(temporary.c_str());
    throw std::runtime_error(path + ": cannot rename the temporary file into place: " + error.message());
  }
}

std::vector<PatchMatchEntry> ReadPatchMatchConfig(const std::string& path) {
  return ParsePatchMatchConfig(ReadConfigText(path), path);
}

std::vector<PatchMatchEntry> ParsePatchMatchConfig(const std::string& text, const std::string& path) {
  const auto lines = ConfigLines(text);
  if (lines.size() % 2 != 0) {
    throw std::runtime_error(path + ": line " + std::to_string(lines.back().first) + ": reference image '" +
                             lines.back().second + "' has no source line after it");
  }
  std::vector<PatchMatchEntry> entries;
  for (size_t i = 0; i < lines.size(); i += 2) {
    PatchMatchEntry entry;
    entry.reference = lines[i].second;
    const std::string& sources = lines[i + 1].second;
    const int line_number = lines[i + 1].first;
    std::vector<std::string> items = SplitCommaList(sources);
    items.erase(std::remove(items.begin(), items.end(), std::string()), items.end());  // "a,,b" as COLMAP reads it
    if (items.empty()) {
      throw std::runtime_error(path + ": line " + std::to_string(line_number) + ": empty source list");
    }
    if (items[0] == "__auto__") {
      entry.kind = PatchMatchEntry::Kind::kAuto;
      if (items.size() != 2) {
        throw std::runtime_error(path + ": line " + std::to_string(line_number) + ": expected '__auto__, N', got '" +
                                 sources + "'");
      }
      try {
        size_t used = 0;
        entry.auto_count = std::stoi(items[1], &used);
        if (used != items[1].size() || entry.auto_count <= 0) throw std::invalid_argument("count");
      } catch (const std::exception&) {
        throw std::runtime_error(path + ": line " + std::to_string(line_number) +
                                 ": '__auto__' needs a positive count, got '" + items[1] + "'");
      }
    } else if (items[0] == "__all__") {
      entry.kind = PatchMatchEntry::Kind::kAll;
      if (items.size() != 1) {
        throw std::runtime_error(path + ": line " + std::to_string(line_number) + ": '__all__' takes no names");
      }
    } else {
      entry.kind = PatchMatchEntry::Kind::kExplicit;
      entry.source_names = items;
    }
    entries.push_back(std::move(entry));
  }
  return entries;
}

void WritePatchMatchConfig(const std::string& path, const std::vector<PatchMatchEntry>& entries) {
  std::ostringstream out;
  for (const auto& entry : entries) {
    out << entry.reference << "\n";
    switch (entry.kind) {
      case PatchMatchEntry::Kind::kAuto:
        out << "__auto__, " << entry.auto_count << "\n";
        break;
      case PatchMatchEntry::Kind::kAll:
        out << "__all__\n";
        break;
      case PatchMatchEntry::Kind::kExplicit:
        for (size_t i = 0; i < entry.source_names.size(); ++i) {
          out << (i ? ", " : "") << entry.source_names[i];
        }
        out << "\n";
        break;
    }
  }
  WriteFileAtomically(path, out.str());
}

std::vector<std::string> ReadFusionConfig(const std::string& path) {
  std::vector<std::string> names;
  for (const auto& [number, line] : ConfigLines(ReadConfigText(path))) names.push_back(line);
  return names;
}

void WriteFusionConfig(const std::string& path, const std::vector<std::string>& names) {
  std::ostringstream out;
  for (const auto& name : names) out << name << "\n";
  WriteFileAtomically(path, out.str());
}

Workspace::Workspace(const std::string& path, bool check_images) : path_(path) {
  if (fs::exists(path) && !fs::is_directory(path)) {
    throw std::runtime_error(path + ": is a file, not a workspace folder");
  }
  if (!fs::is_directory(path)) throw std::runtime_error(path + ": workspace folder does not exist");
  const std::string sparse = (fs::path(path) / "sparse").string();
  if (!fs::is_directory(sparse)) {
    throw std::runtime_error(sparse +
                             ": missing sparse/ folder; is this a dense workspace written by "
                             "`colmap image_undistorter --output_type COLMAP`?");
  }
  model_ = ReadSparseModel(sparse);
  for (const auto& [id, camera] : model_.cameras) {
    if (!camera.IsPinhole()) {
      throw std::runtime_error(sparse + ": camera " + std::to_string(id) + " uses the " +
                               CameraModelName(camera.model) +
                               " model; dense stereo needs undistorted PINHOLE or SIMPLE_PINHOLE cameras: run "
                               "`colmap image_undistorter --output_type COLMAP` and use its output folder");
    }
  }
  if (model_.images.empty()) throw std::runtime_error(sparse + ": the sparse model has no registered images");
  for (const auto& [id, image] : model_.images) {
    const Camera& camera = model_.cameras.at(image.camera_id);
    View view;
    view.image_id = id;
    view.name = image.name;
    view.image_path = (fs::path(path) / "images" / image.name).string();
    view.width = static_cast<int>(camera.width);
    view.height = static_cast<int>(camera.height);
    view.K = camera.K();
    view.R = image.R();
    view.t = image.tvec;
    std::set<uint64_t> unique;
    for (int64_t point_id : image.point3D_ids) {
      if (point_id != kInvalidPoint3DId) unique.insert(static_cast<uint64_t>(point_id));
    }
    view.point3D_ids.assign(unique.begin(), unique.end());
    if (check_images && !fs::is_regular_file(view.image_path)) {
      throw std::runtime_error(view.image_path + ": image of the sparse model is missing on disk");
    }
    if (!index_by_name_.emplace(view.name, views_.size()).second) {
      throw std::runtime_error(sparse + ": image name " + view.name + " appears twice");
    }
    views_.push_back(std::move(view));
  }
}

size_t Workspace::ViewIndex(const std::string& name) const {
  const auto it = index_by_name_.find(name);
  if (it == index_by_name_.end()) {
    throw std::runtime_error(path_ + ": no image named " + QuotedName(name) + " in the sparse model");
  }
  return it->second;
}

bool Workspace::HasView(const std::string& name) const { return index_by_name_.count(name) > 0; }

std::string Workspace::StereoPath() const { return (fs::path(path_) / "stereo").string(); }

std::string Workspace::PatchMatchConfigPath() const { return (fs::path(StereoPath()) / "patch-match.cfg").string(); }

std::string Workspace::FusionConfigPath() const { return (fs::path(StereoPath()) / "fusion.cfg").string(); }

std::string Workspace::DepthMapPath(const std::string& name, const std::string& type) const {
  return (fs::path(StereoPath()) / "depth_maps" / (name + "." + type + ".bin")).string();
}

std::string Workspace::NormalMapPath(const std::string& name, const std::string& type) const {
  return (fs::path(StereoPath()) / "normal_maps" / (name + "." + type + ".bin")).string();
}

std::string Workspace::ConfidenceMapPath(const std::string& name) const {
  return (fs::path(StereoPath()) / "confidence_maps" / (name + ".bin")).string();
}

std::vector<PatchMatchEntry> Workspace::ReadPatchMatchEntries() const {
  const std::string config = PatchMatchConfigPath();
  std::vector<PatchMatchEntry> entries;
  if (!fs::exists(config)) {
    for (const auto& view : views_) {
      PatchMatchEntry entry;
      entry.reference = view.name;
      entry.kind = PatchMatchEntry::Kind::kAuto;
      entry.auto_count = 20;
      entries.push_back(entry);
    }
    return entries;
  }
  entries = ReadPatchMatchConfig(config);
  if (entries.empty()) {
    throw std::runtime_error(config + ": lists no views (remove the file to process every view, as COLMAP does)");
  }
  std::set<std::string> seen;
  for (const auto& entry : entries) {
    if (!HasView(entry.reference)) {
      throw std::runtime_error(config + ": reference image " + QuotedName(entry.reference) +
                               " is not in the sparse model");
    }
    if (!seen.insert(entry.reference).second) {
      throw std::runtime_error(config + ": reference image " + QuotedName(entry.reference) + " is listed twice");
    }
    for (const auto& source : entry.source_names) {
      if (!HasView(source)) {
        throw std::runtime_error(config + ": source image " + QuotedName(source) + " of reference " +
                                 QuotedName(entry.reference) + " is not in the sparse model");
      }
      if (source == entry.reference) {
        throw std::runtime_error(config + ": reference image " + QuotedName(entry.reference) +
                                 " lists itself as a source");
      }
    }
  }
  return entries;
}

std::string QuotedName(const std::string& name) {
  // Bytes a terminal does not show (control characters, a byte-order mark, zero-width and no-break spaces)
  // are written as \xNN, so a name that differs only by them is visibly different.
  static const std::vector<std::string> kInvisible = {"\xEF\xBB\xBF", "\xE2\x80\x8B", "\xC2\xA0"};
  std::ostringstream out;
  out << "'";
  for (size_t i = 0; i < name.size();) {
    bool escaped = false;
    for (const std::string& invisible : kInvisible) {
      if (name.compare(i, invisible.size(), invisible) == 0) {
        for (const unsigned char byte : invisible) {
          out << "\\x" << std::hex << std::uppercase << static_cast<int>(byte) << std::dec << std::nouppercase;
        }
        i += invisible.size();
        escaped = true;
        break;
      }
    }
    if (escaped) continue;
    const unsigned char byte = static_cast<unsigned char>(name[i++]);
    if (byte < 0x20 || byte == 0x7F) {
      out << "\\x" << std::hex << std::uppercase << (byte < 0x10 ? "0" : "") << static_cast<int>(byte) << std::dec
          << std::nouppercase;
    } else {
      out << static_cast<char>(byte);
    }
  }
  out << "'";
  return out.str();
}

size_t RemoveStaleTemporaryFiles(const std::string& folder) {
  if (!fs::is_directory(folder)) return 0;
  const std::string host = HostName();
  const auto now = fs::file_time_type::clock::now();
  size_t removed = 0;
  std::error_code error;
  for (auto it = fs::recursive_directory_iterator(folder, error); !error && it != fs::recursive_directory_iterator();
       it.increment(error)) {
    if (!it->is_regular_file(error)) continue;
    const std::string file_name = it->path().filename().string();
    const size_t at = file_name.rfind(kTemporaryInfix);
    if (at == std::string::npos) continue;
    // <target>.tmp.<pid>.<counter>[.<host>]; files without a host are of this host (older writers).
    std::stringstream fields(file_name.substr(at + std::string(kTemporaryInfix).size()));
    std::string pid_text, counter_text, writer_host;
    std::getline(fields, pid_text, '.');
    std::getline(fields, counter_text, '.');
    std::getline(fields, writer_host);
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos || counter_text.empty() ||
        counter_text.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    bool stale = false;
    if (writer_host.empty() || writer_host == host) {
      const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
      stale = pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH;
    } else {
      // Another machine's writer: a map is written in well under a second, an hour-old temporary is dead.
      const auto modified = fs::last_write_time(it->path(), error);
      stale = !error && now - modified > std::chrono::hours(1);
    }
    if (stale && fs::remove(it->path(), error)) ++removed;
  }
  return removed;
}

}  // namespace mvs
