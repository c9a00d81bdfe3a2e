// SPDX-License-Identifier: BSD-3-Clause
// Values of the command-line (and .ini) options that several commands, and the runs in the libraries they drive
// (pointmvsnet/training/training_run.h, network_evaluation.h), share: number lists and common checks. Each
// error names the command and the option as the command line spells them.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace mvs {

// "0.125,0.25,0.5" -> {0.125, 0.25, 0.5}; throws naming `command` and `option` on an item that is not a number.
std::vector<double> ParseNumberList(const std::string& text, const std::string& command, const std::string& option);

// The shortest text that reads back as exactly `value` (17 significant digits at most): files and records that
// are compared or read again.
std::string FormatDouble(double value);

// "a, b,,c " -> {"a", "b", "", "c"}: every item between commas, white space around it trimmed (inner spaces are
// part of a name); "" -> {}. The one splitter of comma lists: options reject empty items (ParseNameList),
// patch-match.cfg's source lines skip them, as COLMAP's reader does.
std::vector<std::string> SplitCommaList(const std::string& text);

// SplitCommaList's items; throws naming `command` and `option` on an empty item ("a,,b", "a,", " ").
std::vector<std::string> ParseNameList(const std::string& text, const std::string& command, const std::string& option);

// "a, b, c, ... (n more)": at most `limit` names, then how many more (messages about many views).
std::string JoinFirst(const std::vector<std::string>& names, size_t limit);

// Checks several commands share; each throws std::invalid_argument "<command>: <option> must be ...".
// An image size limit: -1 (none) or >= 64 pixels (the network's smallest input).
void CheckImageSizeLimit(int value, const std::string& command, const std::string& option);
// Sources the variance leaves out per sample: >= 0, or -1 for what the weights were trained with.
void CheckDropWorstSources(int value, const std::string& command, const std::string& option);

}  // namespace mvs
