// SPDX-License-Identifier: BSD-3-Clause
// What an error about an option says: its name as the user wrote it, and the nearest option it may be a typo of
// (for the command line and for project (.ini) files alike).
#pragma once

#include <boost/program_options.hpp>

#include <string>

namespace mvs {

// The executable's name, as usage lines and errors print it ("colmap_pointmvsnet" unless set, as RunCommandLine
// sets it).
const std::string& ProgramName();
void SetProgramName(const std::string& name);

// " (did you mean --X?)" for the option name nearest to `name`, when one is near enough to be a typo; else "".
std::string NearestOptionHint(const std::string& name, const boost::program_options::options_description& options);

// "--Section.name=value" or "Section.name" -> "Section.name".
std::string OptionName(const std::string& text);

// The message of a boost::program_options error. Its what() substitutes the user's words into a template until no
// placeholder is left, so a value holding one ("%value%") never returns (boost 1.74). When the input held a '%'
// (`input_has_percent`) the message is composed here from the error's type and option instead.
std::string ProgramOptionsMessage(const boost::program_options::error& error, bool input_has_percent);

}  // namespace mvs
