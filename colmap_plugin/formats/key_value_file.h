// SPDX-License-Identifier: BSD-3-Clause
// Text files of "<key> <value>" lines (a scene folder's gt/scene_info.txt): one value by its key.
#pragma once

#include <string>

namespace mvs {

// The first word after `key` on the first line that starts with it. Throws std::runtime_error naming the file when
// it cannot be opened or has no such line.
std::string KeyValueFileValue(const std::string& path, const std::string& key);

// The same value as a number; throws naming the file and key when it is not one.
double KeyValueFileNumber(const std::string& path, const std::string& key);

}  // namespace mvs
