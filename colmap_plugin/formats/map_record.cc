// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/map_record.h"

#include "colmap_plugin/formats/workspace.h"

#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace mvs {

namespace fs = std::filesystem;

std::string MapRecord::Get(const std::string& key) const {
  const auto found = values.find(key);
  return found == values.end() ? "" : found->second;
}

std::string MapRecord::ToText() const {
  std::ostringstream text;
  for (const auto& [key, value] : values) text << key << "=" << value << "\n";
  return text.str();
}

MapRecord MapRecord::Parse(const std::string& text, const std::string& path) {
  MapRecord record;
  std::istringstream lines(text);
  int number = 0;
  for (std::string line; std::getline(lines, line);) {
    ++number;
    if (line.empty()) continue;
    const size_t equals = line.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw std::runtime_error(path + ": line " + std::to_string(number) + " is not key=value (a damaged record)");
    }
    if (!record.values.emplace(line.substr(0, equals), line.substr(equals + 1)).second) {
      throw std::runtime_error(path + ": line " + std::to_string(number) + " repeats " + line.substr(0, equals));
    }
  }
  return record;
}

std::string MapRecord::DifferencesTo(const MapRecord& wanted) const {
  std::string differences;
  const auto add = [&](const std::string& key, const std::string& had, const std::string& want) {
    differences += (differences.empty() ? "" : ", ") + key + " " + had + " -> " + want;
  };
  for (const auto& [key, value] : wanted.values) {
    const auto found = values.find(key);
    if (found == values.end())
      add(key, "(none)", value);
    else if (found->second != value)
      add(key, found->second, value);
  }
  for (const auto& [key, value] : values) {
    if (!wanted.values.count(key)) add(key, value, "(none)");
  }
  return differences;
}

std::string MapRecordPath(const Workspace& workspace, const std::string& view_name) {
  return (fs::path(workspace.StereoPath()) / "records" / (view_name + ".txt")).string();
}

std::optional<MapRecord> ReadMapRecord(const std::string& path) {
  if (!fs::exists(path)) return std::nullopt;
  if (fs::is_directory(path)) throw std::runtime_error(path + ": is a folder, not a map record");
  return MapRecord::Parse(ReadFileContents(path), path);
}

void WriteMapRecord(const std::string& path, const MapRecord& record) {
  fs::create_directories(fs::path(path).parent_path());
  WriteFileAtomically(path, record.ToText());
}

}  // namespace mvs
