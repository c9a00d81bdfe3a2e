// SPDX-License-Identifier: BSD-3-Clause
// Test helper: runs a registered command in-process, `args` starting with the command's name, as main() does.
#pragma once

#include "colmap_plugin/commands/command.h"

#include <string>
#include <vector>

namespace mvs {

inline int RunCommand(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  return CommandRegistry().at(args.at(0)).run(static_cast<int>(argv.size()), argv.data());
}

}  // namespace mvs
