// SPDX-License-Identifier: BSD-3-Clause
// What made a view's maps, beside them: stereo/records/<name>.txt, one key=value line per setting that changes
// the maps (the method, its options, the weights' hash, the image size, the sources). A later run compares its
// own record with it to tell maps that are current from maps made otherwise, instead of trusting file times.
#pragma once

#include <map>
#include <optional>
#include <string>

namespace mvs {

class Workspace;

struct MapRecord {
  std::map<std::string, std::string> values;

  void Set(const std::string& key, const std::string& value) { values[key] = value; }
  std::string Get(const std::string& key) const;  // "" when absent
  std::string ToText() const;                     // sorted key=value lines
  // Throws naming `path` on a line without '=' or a key given twice (a damaged record).
  static MapRecord Parse(const std::string& text, const std::string& path);
  // "" when `wanted` has the same values, else each differing key with both values, "key had -> wanted", comma
  // separated (keys only one side has show "(none)" on the other).
  std::string DifferencesTo(const MapRecord& wanted) const;
};

// stereo/records/<view name>.txt
std::string MapRecordPath(const Workspace& workspace, const std::string& view_name);
// The record of a view; nullopt when there is none. Throws naming the file when it is unreadable or damaged.
std::optional<MapRecord> ReadMapRecord(const std::string& path);
// Written to a temporary file and renamed into place (WriteFileAtomically); creates stereo/records/.
void WriteMapRecord(const std::string& path, const MapRecord& record);

}  // namespace mvs
