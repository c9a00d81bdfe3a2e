// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/key_value_file.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mvs {

std::string KeyValueFileValue(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string name, value;
    if (words >> name >> value && name == key) return value;
  }
  throw std::runtime_error(path + ": no '" + key + "' line");
}

double KeyValueFileNumber(const std::string& path, const std::string& key) {
  const std::string text = KeyValueFileValue(path, key);
  std::istringstream in(text);
  double value = 0;
  if (!(in >> value) || !in.eof()) throw std::runtime_error(path + ": '" + key + "' is not a number: " + text);
  return value;
}

}  // namespace mvs
