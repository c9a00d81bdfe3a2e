// SPDX-License-Identifier: BSD-3-Clause
// COLMAP-style project files (--project_path FILE.ini): "[Section]" headers and "name=value" lines, as
// boost::program_options reads them, with every error naming the file.
#pragma once

#include <boost/program_options.hpp>

#include <string>

namespace mvs {

// Stores the values of `text`, the project file `path`, into `vm` for `command`'s `options`. An unknown option, a
// malformed line or a value of the wrong type throws std::runtime_error naming `path` (and, for an unknown option,
// the nearest known one).
void StoreProjectFile(const std::string& text, const std::string& path, const std::string& command,
                      const boost::program_options::options_description& options,
                      boost::program_options::variables_map* vm);

}  // namespace mvs
