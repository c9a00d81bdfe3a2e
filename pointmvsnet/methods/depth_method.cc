// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/methods/depth_method.h"

#include <map>
#include <stdexcept>

namespace mvs {
namespace {

std::map<std::string, DepthMethodFactory>& Registry() {
  static std::map<std::string, DepthMethodFactory> registry;
  return registry;
}

}  // namespace

DepthMethodRegistrar::DepthMethodRegistrar(const std::string& name, DepthMethodFactory factory) {
  Registry()[name] = std::move(factory);
}

std::vector<std::string> DepthMethodNames() {
  std::vector<std::string> names;
  for (const auto& [name, factory] : Registry()) names.push_back(name);
  return names;
}

bool IsDepthMethod(const std::string& name) { return Registry().count(name) > 0; }

std::unique_ptr<DepthMethod> CreateDepthMethod(const std::string& name, const DepthMethodOptions& options) {
  const auto it = Registry().find(name);
  if (it == Registry().end()) {
    std::string known;
    for (const std::string& candidate : DepthMethodNames()) known += (known.empty() ? "" : ", ") + candidate;
    throw std::invalid_argument("unknown stereo method '" + name + "' (known: " + known + ")");
  }
  return it->second(options);
}

}  // namespace mvs
