// SPDX-License-Identifier: BSD-3-Clause
// The executables' commands: each command file registers itself with MVS_REGISTER_COMMAND, so adding a
// command touches only its own file. colmap_pointmvsnet links the product's commands, colmap_pointmvsnet_research
// the research tools' (pointmvsnet/research/commands/); both run them through RunCommandLine.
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

// The whole of an executable's main(): dispatch to the registered command argv[1] (`--version` runs `version`),
// usage with `description` for none, `help` or an unknown one; a thrown error prints "ERROR: ..." and returns 1.
int RunCommandLine(const std::string& program, const std::string& description, int argc, char** argv);

// Named sets of option values, as `colmap automatic_reconstructor --quality` has: the string option `selector`
// names one, and its values apply to every option of it the user did not give (on the command line or in the
// --project_path file), so a preset is a starting point that single options still change.
struct OptionPresets {
  std::string selector;  // an option of the description, e.g. "PatchMatchStereo.preset"
  // preset name -> (option name, value as it would be typed); a preset with no values is the defaults.
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> values;
};

// Parses `argv` (argv[0] = command name) into `options`. Prints the options with their defaults and
// returns false on --help / -h; throws with a clear message on unknown or malformed options.
// Accepts --project_path <file.ini> like COLMAP: options may also come from an ini file.
// With `presets`, the chosen preset's values fill the options not given; an unknown preset name is an error.
bool ParseCommandOptions(const std::string& command, const std::string& summary,
                         boost::program_options::options_description& options, int argc, char** argv,
                         const OptionPresets* presets = nullptr);

// A double option defaulting to *target whose default prints as "0.05" in --help, not "0.050000000000000003".
boost::program_options::typed_value<double>* DoubleValue(double* target);

}  // namespace mvs
