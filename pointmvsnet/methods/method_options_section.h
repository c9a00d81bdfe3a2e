// SPDX-License-Identifier: BSD-3-Clause
// A depth method's own command-line options, declared in the method's file: --<Section>.<name> in
// patch_match_stereo, dense and batch, with its default in --help, parsed into the method's options group in
// DepthMethodOptions (where the method's factory reads it), and written into each view's record, so that a changed
// value recomputes that method's maps on a resumed run.
//
// The shipped methods' options (--PointMVSNet.*, --PlaneSweep.*) are read by further stages of the pipeline too (the
// sweep candidates, the adaptation, the memory estimate, the record), so StereoOptions holds them and the runner
// fills their groups; a method whose options only it reads declares them here.
#pragma once

#include "colmap_plugin/formats/option_values.h"
#include "pointmvsnet/methods/depth_method.h"

#include <boost/program_options.hpp>

#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace mvs {

// A registered method's option section: its options bound to its group in a DepthMethodOptions, and their values
// as text.
struct MethodOptionsSection {
  std::string method;   // the registered method's name
  std::string section;  // its options are --<section>.<name>
  std::function<void(boost::program_options::options_description*, DepthMethodOptions*)> declare;
  // ("<section>.<name>", value) of every option, from the group in `values`.
  std::function<std::vector<std::pair<std::string, std::string>>(const DepthMethodOptions& values)> values;
};

// Sections in method-name order.
const std::vector<MethodOptionsSection>& MethodOptionsSections();
void RegisterMethodOptionsSection(MethodOptionsSection section);

// Every registered section's options, a titled group each, added to `options`, bound to the groups in `values`.
void AddMethodOptions(boost::program_options::options_description* options, DepthMethodOptions* values);
// The values of `method`'s own options in `values` (empty for a method that declares none), for its record.
std::vector<std::pair<std::string, std::string>> MethodOptionValues(const std::string& method,
                                                                    const DepthMethodOptions& values);

// What a method's file declares: each option as a member of its options group.
template <typename Group>
class MethodOptions {
 public:
  template <typename T>
  void Add(const std::string& name, T Group::*member, const std::string& help) {
    static_assert(std::is_arithmetic_v<T> || std::is_same_v<T, std::string>, "options are numbers, flags or text");
    options_.push_back(Option{name, help,
                              [member](Group& group) -> boost::program_options::value_semantic* {
                                T* target = &(group.*member);
                                return boost::program_options::value<T>(target)->default_value(*target, Text(*target));
                              },
                              [member](const Group& group) { return Text(group.*member); }});
  }

 private:
  template <typename>
  friend struct MethodOptionsRegistrar;
  template <typename T>
  static std::string Text(const T& value) {
    if constexpr (std::is_same_v<T, std::string>)
      return value;
    else if constexpr (std::is_floating_point_v<T>)
      return FormatDouble(value);
    else
      return std::to_string(value);
  }
  struct Option {
    std::string name, help;
    std::function<boost::program_options::value_semantic*(Group&)> bind;
    std::function<std::string(const Group&)> text;
  };
  std::vector<Option> options_;
};

template <typename Group>
struct MethodOptionsRegistrar {
  MethodOptionsRegistrar(const std::string& method, const std::string& section,
                         void (*declare)(MethodOptions<Group>* options)) {
    auto declared = std::make_shared<MethodOptions<Group>>();
    declare(declared.get());
    RegisterMethodOptionsSection(MethodOptionsSection{
        method, section,
        [declared, section](boost::program_options::options_description* options, DepthMethodOptions* values) {
          Group& group = values->Mutable<Group>();
          for (const auto& option : declared->options_) {
            options->add_options()((section + "." + option.name).c_str(), option.bind(group), option.help.c_str());
          }
        },
        [declared, section](const DepthMethodOptions& values) {
          std::vector<std::pair<std::string, std::string>> texts;
          for (const auto& option : declared->options_)
            texts.emplace_back(section + "." + option.name, option.text(values.Get<Group>()));
          return texts;
        }});
  }
};

// MVS_REGISTER_METHOD_OPTIONS(Group, "method", "Section", declare): `declare(MethodOptions<Group>*)` adds the
// options; the method's factory reads them as options.Get<Group>().
#define MVS_REGISTER_METHOD_OPTIONS(Group, method, section, declare) \
  static ::mvs::MethodOptionsRegistrar<Group> mvs_method_options_registrar_##declare(method, section, declare)

}  // namespace mvs
