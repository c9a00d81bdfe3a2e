// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/methods/depth_method.h"

#include <map>
#include <stdexcept>

namespace mvs {
namespace {

struct RegisteredMethod {
  DepthMethodFactory factory;
  DepthMethodTraits traits;
};

std::map<std::string, RegisteredMethod>& Registry() {
  static std::map<std::string, RegisteredMethod> registry;
  return registry;
}

const RegisteredMethod& Registered(const std::string& name) {
  const auto it = Registry().find(name);
  if (it == Registry().end()) {
    std::string known;
    for (const std::string& candidate : DepthMethodNames()) known += (known.empty() ? "" : ", ") + candidate;
    throw std::invalid_argument("unknown stereo method '" + name + "' (known: " + known + ")");
  }
  return it->second;
}

}  // namespace

DepthMethodRegistrar::DepthMethodRegistrar(const std::string& name, DepthMethodFactory factory,
                                           DepthMethodTraits traits) {
  Registry()[name] = RegisteredMethod{std::move(factory), traits};
}

std::vector<std::string> DepthMethodNames() {
  std::vector<std::string> names;
  for (const auto& [name, factory] : Registry()) names.push_back(name);
  return names;
}

bool IsDepthMethod(const std::string& name) { return Registry().count(name) > 0; }

std::unique_ptr<DepthMethod> CreateDepthMethod(const std::string& name, const DepthMethodOptions& options) {
  return Registered(name).factory(options);
}

DepthMethodTraits DepthMethodTraitsOf(const std::string& name) { return Registered(name).traits; }

}  // namespace mvs
