// SPDX-License-Identifier: BSD-3-Clause
// How much memory one view of patch_match_stereo needs, estimated from the options and the image size before
// any work, and what this machine can give: a run whose largest view cannot fit is refused with both figures
// instead of ending in the kernel's OOM killer minutes later.
#pragma once

#include "colmap_plugin/stereo/stereo_runner.h"

#include <cstdint>
#include <string>

namespace mvs {

// Peak resident bytes of the whole process while it computes one view of `width` x `height` (before
// max_image_size), with `num_views` views (reference and sources). A linear model of the terms that grow: the
// maps' pixels, the pixels of the network's and the sweeps' working images, the network's coarse volume (planes x
// coarse cells at its working size) and its last PointFlow tile, fitted to measured peaks from 320x240 to 2832x2128,
// from 96 to 1536 planes, with the presets and every stage at the maps' size; it errs on the high side
// (docs/benchmark.md, "Memory").
int64_t EstimateViewPeakBytes(const StereoOptions& options, int width, int height, int num_views);

struct MachineMemory {
  int64_t total_bytes = -1;               // MemTotal (-1: unknown)
  int64_t available_bytes = -1;           // MemAvailable: what can be allocated without swapping (-1: unknown)
  int64_t address_space_left_bytes = -1;  // RLIMIT_AS (ulimit -v) less what the process maps now (-1: no limit)
  // The bytes a run may count on: the smaller of the available memory and the address space left.
  int64_t UsableBytes() const;
};
MachineMemory ReadMachineMemory();  // /proc/meminfo and getrlimit

// "" when the view fits, else one line naming the view, the estimate and the machine's memory, and what to change.
std::string ViewMemoryProblem(const StereoOptions& options, const std::string& view_name, int width, int height,
                              int num_views, const MachineMemory& memory);

// "1.8 GB", "740 MB".
std::string FormatBytes(int64_t bytes);

}  // namespace mvs
