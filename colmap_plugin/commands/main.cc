// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet <command> [--Section.option value ...]: dense stereo for COLMAP workspaces.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/option_hints.h"

#include <cstring>
#include <exception>
#include <iostream>

#ifdef MVS_WITH_JEMALLOC
// jemalloc reads this at start-up. Decay off: freed pages stay mapped, so the large tensors of every view
// (and training step) do not page-fault again (docs/benchmark.md: 640x480 4.0 s against glibc's 5.2 s).
extern "C" const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1";
#endif

namespace {

void PrintUsage() {
  std::cout << "colmap_pointmvsnet: learned dense stereo (Point-MVSNet) for COLMAP workspaces\n\n"
               "Usage: colmap_pointmvsnet <command> [options]   (each command takes --help)\n\nCommands:\n";
  for (const auto& [name, info] : mvs::CommandRegistry()) {
    std::cout << "  " << name << std::string(name.size() < 22 ? 22 - name.size() : 1, ' ') << info.summary << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "help" || std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help") {
    PrintUsage();
    return argc < 2 ? 1 : 0;
  }
  // `--version` as COLMAP users expect it: the `version` command with its defaults.
  const std::string command = std::string(argv[1]) == "--version" ? "version" : argv[1];
  const auto it = mvs::CommandRegistry().find(command);
  if (it == mvs::CommandRegistry().end()) {
    std::cerr << "ERROR: unknown command '" << command << "'\n";
    PrintUsage();
    return 1;
  }
  try {
    return it->second.run(argc - 1, argv + 1);
  } catch (const boost::program_options::error& e) {
    bool has_percent = false;
    for (int i = 1; i < argc; ++i) has_percent = has_percent || std::strchr(argv[i], '%') != nullptr;
    std::cerr << "ERROR: " << command << ": " << mvs::ProgramOptionsMessage(e, has_percent) << " (see --help)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "ERROR: " << e.what() << "\n";
    return 1;
  }
}
