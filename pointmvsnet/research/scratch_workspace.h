// SPDX-License-Identifier: BSD-3-Clause
// What the comparisons and benchmarks run each method in: a workspace beside a dense one, sharing its images and
// sparse model, so that every run writes its own maps from empty ones.
#pragma once

#include <string>
#include <vector>

namespace mvs {

// Replaces `workspace` with links to `dense`'s images/ and sparse/, copies of its stereo/patch-match.cfg (and
// fusion.cfg when there is one), and empty stereo/{depth,normal,confidence}_maps/.
void MakeScratchWorkspace(const std::string& dense, const std::string& workspace);

// An option value that holds options ("--PatchMatchStereo.preset fast --PlaneSweep.num_planes 32"), as words.
std::vector<std::string> OptionWords(const std::string& text);

}  // namespace mvs
