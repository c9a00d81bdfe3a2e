// SPDX-License-Identifier: BSD-3-Clause
// A depth method's own command-line options, declared in the method's file: --<Section>.<name> in
// patch_match_stereo, dense and batch, with its default in --help, parsed into the method's options group in
// DepthMethodOptions (where the method's factory reads it), and written into each view's record, so that a changed
// value recomputes that method's maps on a resumed run.
//
// The plane sweep declares its --PlaneSweep.* so (plane_sweep_method.cc; the network's sweep candidates start from
// the same group, and its record is the pipeline's). The network's --PointMVSNet.* stay StereoOptions' fields: the
// adaptation, the memory estimate, the device checks and the record read most of them.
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
  std::string caption;  // the title of its options in --help
  std::function<void(boost::program_options::options_description*, DepthMethodOptions*)> declare;
  // Completes and checks the group in `values` after parsing; may be empty.
  std::function<void(DepthMethodOptions* values, const std::string& command)> finish;
  // ("<section>.<name>", value) of every option, from the group in `values`, for the method's record; empty for a
  // method that records its options itself.
  std::function<std::vector<std::pair<std::string, std::string>>(const DepthMethodOptions& values)> values;
};

// Sections in method-name order.
const std::vector<MethodOptionsSection>& MethodOptionsSections();
void RegisterMethodOptionsSection(MethodOptionsSection section);

// Every registered section's options, a titled group each, added to `options`, bound to the groups in `values`.
void AddMethodOptions(boost::program_options::options_description* options, DepthMethodOptions* values);
// Every section's finishing step on `values`, after parsing: throws std::invalid_argument naming `command` or the
// option.
void FinishMethodOptions(DepthMethodOptions* values, const std::string& command);
// The values of `method`'s own options in `values` (empty for a method that declares none or records its own), for
// its record.
std::vector<std::pair<std::string, std::string>> MethodOptionValues(const std::string& method,
                                                                    const DepthMethodOptions& values);

// What a method's file declares: each option as a field of its options group.
template <typename Group>
class MethodOptions {
 public:
  // An option of a member of the group, of a member of one of its members, or one level deeper.
  template <typename T>
  void Add(const std::string& name, T Group::*member, const std::string& help) {
    AddField<T>(
        name, [member](Group& group) -> T& { return group.*member; }, help);
  }
  template <typename Part, typename T>
  void Add(const std::string& name, Part Group::*part, T Part::*member, const std::string& help) {
    AddField<T>(
        name, [part, member](Group& group) -> T& { return (group.*part).*member; }, help);
  }
  template <typename Part, typename Inner, typename T>
  void Add(const std::string& name, Part Group::*part, Inner Part::*inner, T Inner::*member, const std::string& help) {
    AddField<T>(
        name, [part, inner, member](Group& group) -> T& { return ((group.*part).*inner).*member; }, help);
  }
  // The title of the options in --help (default: "Method <name> (--<Section>.*)").
  void Caption(const std::string& caption) { caption_ = caption; }
  // Run after parsing: parse text fields (throw std::invalid_argument naming `command` and the option).
  void Finish(std::function<void(Group&, const std::string& command)> finish) { finish_ = std::move(finish); }
  // The method writes these options into its record itself: they are not added as <Section>.<name> keys.
  void RecordedByTheMethod() { recorded_ = false; }

 private:
  template <typename>
  friend struct MethodOptionsRegistrar;
  // An option of the field `field` gives of the group.
  template <typename T>
  void AddField(const std::string& name, std::function<T&(Group&)> field, const std::string& help) {
    static_assert(std::is_arithmetic_v<T> || std::is_same_v<T, std::string>, "options are numbers, flags or text");
    options_.push_back(Option{name, help,
                              [field](Group& group) -> boost::program_options::value_semantic* {
                                T* target = &field(group);
                                return boost::program_options::value<T>(target)->default_value(*target, Text(*target));
                              },
                              [field](const Group& group) { return Text(field(const_cast<Group&>(group))); }});
  }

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
  std::string caption_;
  std::function<void(Group&, const std::string&)> finish_;
  bool recorded_ = true;
};

template <typename Group>
struct MethodOptionsRegistrar {
  MethodOptionsRegistrar(const std::string& method, const std::string& section,
                         void (*declare)(MethodOptions<Group>* options)) {
    auto declared = std::make_shared<MethodOptions<Group>>();
    declare(declared.get());
    MethodOptionsSection registered;
    registered.method = method;
    registered.section = section;
    registered.caption =
        declared->caption_.empty() ? "Method " + method + " (--" + section + ".*)" : declared->caption_;
    registered.declare = [declared, section](boost::program_options::options_description* options,
                                             DepthMethodOptions* values) {
      Group& group = values->Mutable<Group>();
      for (const auto& option : declared->options_) {
        options->add_options()((section + "." + option.name).c_str(), option.bind(group), option.help.c_str());
      }
    };
    if (declared->finish_) {
      registered.finish = [declared](DepthMethodOptions* values, const std::string& command) {
        declared->finish_(values->Mutable<Group>(), command);
      };
    }
    if (declared->recorded_) {
      registered.values = [declared, section](const DepthMethodOptions& values) {
        std::vector<std::pair<std::string, std::string>> texts;
        for (const auto& option : declared->options_)
          texts.emplace_back(section + "." + option.name, option.text(values.Get<Group>()));
        return texts;
      };
    }
    RegisterMethodOptionsSection(std::move(registered));
  }
};

// MVS_REGISTER_METHOD_OPTIONS(Group, "method", "Section", declare): `declare(MethodOptions<Group>*)` adds the
// options; the method's factory reads them as options.Get<Group>().
#define MVS_REGISTER_METHOD_OPTIONS(Group, method, section, declare) \
  static ::mvs::MethodOptionsRegistrar<Group> mvs_method_options_registrar_##declare(method, section, declare)

}  // namespace mvs
