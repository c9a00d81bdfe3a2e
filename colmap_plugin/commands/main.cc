// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet <command> [--Section.option value ...]: dense stereo for COLMAP workspaces.
#include "colmap_plugin/commands/command.h"

#ifdef MVS_WITH_JEMALLOC
// jemalloc reads this at start-up. Decay off: freed pages stay mapped, so the large tensors of every view
// (and training step) do not page-fault again (docs/benchmark.md).
extern "C" const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1";
#endif

int main(int argc, char** argv) {
  return mvs::RunCommandLine("colmap_pointmvsnet", "learned dense stereo (Point-MVSNet) for COLMAP workspaces", argc,
                             argv);
}
