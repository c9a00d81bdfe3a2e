// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/commands/project_file.h"

#include "colmap_plugin/commands/option_hints.h"

#include <sstream>
#include <stdexcept>

namespace mvs {

void StoreProjectFile(const std::string& text, const std::string& path, const std::string& command,
                      const boost::program_options::options_description& options,
                      boost::program_options::variables_map* vm) {
  namespace po = boost::program_options;
  std::istringstream in(text);
  try {
    po::store(po::parse_config_file(in, options, /*allow_unregistered=*/false), *vm);
  } catch (const po::unknown_option& error) {
    const std::string name = OptionName(error.get_option_name());
    throw std::runtime_error(path + ": unknown option " + name + NearestOptionHint(name, options) + " (see " +
                             ProgramName() + " " + command + " --help)");
  } catch (const po::error& error) {  // a malformed line, a repeated option, a value of the wrong type
    throw std::runtime_error(path + ": " + ProgramOptionsMessage(error, text.find('%') != std::string::npos));
  }
}

}  // namespace mvs
