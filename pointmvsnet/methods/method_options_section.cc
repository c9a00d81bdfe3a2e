// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/methods/method_options_section.h"

#include <algorithm>
#include <stdexcept>

namespace mvs {
namespace {

std::vector<MethodOptionsSection>& Sections() {
  static std::vector<MethodOptionsSection> sections;
  return sections;
}

}  // namespace

const std::vector<MethodOptionsSection>& MethodOptionsSections() { return Sections(); }

void RegisterMethodOptionsSection(MethodOptionsSection section) {
  std::vector<MethodOptionsSection>& sections = Sections();
  for (const MethodOptionsSection& other : sections) {
    if (other.method == section.method || other.section == section.section)
      throw std::logic_error("method options section '" + section.section + "' of '" + section.method +
                             "' registered twice");
  }
  const auto position = std::find_if(sections.begin(), sections.end(),
                                     [&](const MethodOptionsSection& other) { return other.method > section.method; });
  sections.insert(position, std::move(section));
}

void AddMethodOptions(boost::program_options::options_description* options, DepthMethodOptions* values) {
  for (const MethodOptionsSection& section : Sections()) {
    boost::program_options::options_description group(section.caption);
    section.declare(&group, values);
    options->add(group);
  }
}

void FinishMethodOptions(DepthMethodOptions* values, const std::string& command) {
  for (const MethodOptionsSection& section : Sections())
    if (section.finish) section.finish(values, command);
}

std::vector<std::pair<std::string, std::string>> MethodOptionValues(const std::string& method,
                                                                    const DepthMethodOptions& values) {
  for (const MethodOptionsSection& section : Sections())
    if (section.method == method && section.values) return section.values(values);
  return {};
}

}  // namespace mvs
