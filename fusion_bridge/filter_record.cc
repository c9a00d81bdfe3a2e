// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/filter_record.h"

#include "colmap_plugin/formats/file_digest.h"

#include <filesystem>
#include <map>
#include <set>
#include <sstream>

namespace mvs {

namespace fs = std::filesystem;

std::string GeometricFilterRecord(const GeometricFilterOptions& o) {
  std::ostringstream text;
  text.precision(17);
  const ConsistencyOptions& c = o.consistency;
  text << "input_type=" << o.input_type << "\noutput_type=" << o.output_type
       << "\nmax_reprojection_error=" << c.max_reprojection_error
       << "\nmax_relative_depth_error=" << c.max_relative_depth_error
       << "\ncandidates_max_relative_depth_error=" << c.candidates_max_relative_depth_error
       << "\nmin_num_consistent=" << c.min_num_consistent << "\nmany_sources=" << c.many_sources
       << "\nmany_sources_min_num_consistent=" << c.many_sources_min_num_consistent
       << "\nbreak_ties_by_disagreement=" << c.break_ties_by_disagreement
       << "\nmax_num_source_views=" << o.max_num_source_views << "\nalternative_types=";
  for (size_t i = 0; i < o.alternative_types.size(); ++i) text << (i ? "," : "") << o.alternative_types[i];
  text << "\nphotometric_filter=" << o.use_photometric_filter;
  if (o.use_photometric_filter) {
    text << " min_confidence";
    for (const double value : o.photometric.min_confidence) text << " " << value;
  }
  text << "\nnormals=" << o.normals.window_radius << "," << o.normals.window_step << ","
       << o.normals.max_relative_depth_difference << "\n";
  return text.str();
}

std::string FilterInputDigest(const Workspace& workspace, const GeometricFilterOptions& options,
                              const std::string& name) {
  std::string digests;
  const auto add = [&](const std::string& what, const std::string& path) {
    digests += what + ":" + (fs::is_regular_file(path) ? FileSha256(path) : std::string("-")) + "\n";
  };
  add("depth", workspace.DepthMapPath(name, options.input_type));
  add("normal", workspace.NormalMapPath(name, options.input_type));
  for (const std::string& type : options.alternative_types) add(type, workspace.DepthMapPath(name, type));
  return Sha256Hex(digests);
}

std::string FilterRecordPath(const Workspace& workspace, const std::string& output_type) {
  return (fs::path(workspace.StereoPath()) / (output_type + ".filter.txt")).string();
}

std::string FilterRecordMismatch(const Workspace& workspace, const GeometricFilterOptions& options,
                                 const std::vector<std::string>& names) {
  const std::string path = FilterRecordPath(workspace, options.output_type);
  if (!fs::is_regular_file(path)) return path + ": missing (the maps' options are unknown)";
  // Options as key=value lines; one "view=<name>" line per view (names may hold any character but newlines).
  // and one "input=<digest> <name>" per view: the SHA-256 of the maps it read (FilterInputDigest).
  std::map<std::string, std::string> recorded, wanted;
  std::map<std::string, std::string> filtered;  // view -> its inputs' digest ("" in records without one)
  const auto parse = [](const std::string& text, std::map<std::string, std::string>* values,
                        std::map<std::string, std::string>* views) {
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
      const size_t equals = line.find('=');
      if (equals == std::string::npos) continue;
      if (line.compare(0, equals, "view") == 0) {
        views->emplace(line.substr(equals + 1), "");
      } else if (line.compare(0, equals, "input") == 0) {
        const std::string value = line.substr(equals + 1);
        const size_t space = value.find(' ');
        if (space != std::string::npos) (*views)[value.substr(space + 1)] = value.substr(0, space);
      } else {
        (*values)[line.substr(0, equals)] = line.substr(equals + 1);
      }
    }
  };
  parse(ReadFileContents(path), &recorded, &filtered);
  std::map<std::string, std::string> no_views;
  parse(GeometricFilterRecord(options), &wanted, &no_views);
  std::string differences;
  for (const auto& [key, value] : wanted) {
    const auto found = recorded.find(key);
    const std::string had = found == recorded.end() ? "(none)" : found->second;
    if (had != value) differences += (differences.empty() ? "" : ", ") + key + " " + had + " -> " + value;
  }
  if (!differences.empty()) return "the maps were filtered with other options: " + differences;
  for (const std::string& name : names) {
    const auto found = filtered.find(name);
    if (found == filtered.end()) return name + " was not filtered with the others";
    if (found->second != FilterInputDigest(workspace, options, name))
      return name + "'s input maps changed since they were filtered";
  }
  return "";
}

}  // namespace mvs
