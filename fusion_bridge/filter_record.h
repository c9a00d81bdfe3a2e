// SPDX-License-Identifier: BSD-3-Clause
// The geometric filter's record (stereo/<output_type>.filter.txt): the options that made the filtered maps and,
// per view, the SHA-256 of the maps its filter read, so that a later run knows whether they are up to date.
#pragma once

#include "colmap_plugin/formats/workspace.h"
#include "fusion_bridge/geometric_filter.h"

#include <string>
#include <vector>

namespace mvs {

// What decides a filter's output besides its input maps, as "key=value" lines in a fixed order: written beside
// the output maps (FilterRecordPath) so that a later run knows whether they were made with its own options.
std::string GeometricFilterRecord(const GeometricFilterOptions& options);
// stereo/<output_type>.filter.txt: the record of the last filter that wrote <output_type> maps, and its views.
std::string FilterRecordPath(const Workspace& workspace, const std::string& output_type);
// SHA-256 over the maps the filter reads for `name`: its input depth and normal maps and its alternatives' depths.
std::string FilterInputDigest(const Workspace& workspace, const GeometricFilterOptions& options,
                              const std::string& name);
// "" when the maps of `names` were written by a filter with `options`' record from the input maps there now (their
// digests, not file times), else what differs (the keys and both values, that there is no record, that a view was
// not filtered, or that its inputs changed).
std::string FilterRecordMismatch(const Workspace& workspace, const GeometricFilterOptions& options,
                                 const std::vector<std::string>& names);

}  // namespace mvs
