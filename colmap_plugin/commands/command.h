// SPDX-License-Identifier: BSD-3-Clause
// The executable's commands: each command file registers itself with MVS_REGISTER_COMMAND, so adding a
// command touches only its own file.
#pragma once

#include "colmap_plugin/formats/option_values.h"  // ParseNumberList, CheckImageSizeLimit, CheckDropWorstSources

#include <boost/program_options.hpp>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace mvs {

using CommandFunction = std::function<int(int argc, char** argv)>;

struct CommandInfo {
  CommandFunction run;
  std::string summary;
};

std::map<std::string, CommandInfo>& CommandRegistry();

struct CommandRegistrar {
  CommandRegistrar(const std::string& name, CommandFunction run, const std::string& summary) {
    CommandRegistry()[name] = CommandInfo{std::move(run), summary};
  }
};

#define MVS_REGISTER_COMMAND(name, function, summary) \
  static ::mvs::CommandRegistrar mvs_command_registrar_##function(name, function, summary)

// Parses `argv` (argv[0] = command name) into `options`. Prints the options with their defaults and
// returns false on --help / -h; throws with a clear message on unknown or malformed options.
// Accepts --project_path <file.ini> like COLMAP: options may also come from an ini file.
bool ParseCommandOptions(const std::string& command, const std::string& summary,
                         boost::program_options::options_description& options, int argc, char** argv);

// A double option defaulting to *target whose default prints as "0.05" in --help, not "0.050000000000000003".
boost::program_options::typed_value<double>* DoubleValue(double* target);

}  // namespace mvs
