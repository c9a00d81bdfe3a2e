// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet_research <command> [--Section.option value ...]: the tools that make and judge the shipped
// weights; the product's commands are colmap_pointmvsnet's.
#include "colmap_plugin/commands/command.h"

int main(int argc, char** argv) {
  return mvs::RunCommandLine("colmap_pointmvsnet_research",
                             "research tools of colmap_pointmvsnet (scenes, network evaluation, benchmarks, figures)",
                             argc, argv);
}
