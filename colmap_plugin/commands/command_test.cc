// SPDX-License-Identifier: BSD-3-Clause
// The parsing and checks the commands share.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/option_hints.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mvs {
namespace {

std::string ErrorOf(void (*check)(int, const std::string&, const std::string&), int value) {
  try {
    check(value, "some_command", "--Section.option");
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(CommandChecks, NumberListsParseOrNameTheBadItem) {
  EXPECT_EQ(ParseNumberList("0.125,0.25,1", "c", "--o"), (std::vector<double>{0.125, 0.25, 1.0}));
  EXPECT_TRUE(ParseNumberList("", "c", "--o").empty());
  for (const std::string text : {"0.5,half", "0.5,", "1e", "0.5 ,1"}) {
    try {
      ParseNumberList(text, "train", "--Train.flow_scales");
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("train: bad number"), std::string::npos) << error.what();
      EXPECT_NE(std::string(error.what()).find("--Train.flow_scales"), std::string::npos) << error.what();
    }
  }
}

TEST(CommandChecks, NameListsAreTrimmedAndRejectEmptyItems) {
  EXPECT_EQ(SplitCommaList(" a ,\tb c,,"), (std::vector<std::string>{"a", "b c", "", ""}));
  EXPECT_TRUE(SplitCommaList("").empty());
  EXPECT_EQ(ParseNameList("unrefined, sweep", "c", "--o"), (std::vector<std::string>{"unrefined", "sweep"}));
  EXPECT_EQ(ParseNameList(" my image.jpg ,b.png", "c", "--o"), (std::vector<std::string>{"my image.jpg", "b.png"}));
  EXPECT_EQ(ParseNameList("a", "c", "--o"), (std::vector<std::string>{"a"}));
  EXPECT_TRUE(ParseNameList("", "c", "--o").empty());
  for (const std::string text : {"a,", ",a", "a,,b", "a, ,b", " ", ","}) {
    try {
      ParseNameList(text, "geometric_filter", "--GeometricFilter.alternative_types");
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const std::invalid_argument& error) {
      EXPECT_EQ(std::string(error.what()),
                "geometric_filter: empty name in --GeometricFilter.alternative_types '" + text + "'");
    }
  }
}

TEST(CommandChecks, ImageSizeLimitsAreNoneOrAtLeast64) {
  for (const int ok : {-1, 64, 640, 100000}) EXPECT_EQ(ErrorOf(CheckImageSizeLimit, ok), "") << ok;
  for (const int bad : {0, -2, 63, 8}) {
    const std::string error = ErrorOf(CheckImageSizeLimit, bad);
    EXPECT_EQ(error, "some_command: --Section.option must be -1 or >= 64, got " + std::to_string(bad));
  }
}

TEST(CommandChecks, DropWorstSourcesIsACountOrAsTrained) {
  for (const int ok : {-1, 0, 1, 3}) EXPECT_EQ(ErrorOf(CheckDropWorstSources, ok), "") << ok;
  const std::string error = ErrorOf(CheckDropWorstSources, -2);
  EXPECT_NE(error.find("some_command: --Section.option must be >= 0 (or -1: as the weights were trained), got -2"),
            std::string::npos)
      << error;
}

// Parses `words` (after the command name) into the options a stereo-like command declares; "" or the error.
struct Parsed {
  std::string error;
  std::string image_names;
  int num_threads = -1;
  int num_depth_planes = 96;
};
// Two presets: "default" sets nothing, "small" sets the planes and the threads.
const OptionPresets kTestPresets = {
    "preset", {{"default", {}}, {"small", {{"PointMVSNet.num_depth_planes", "32"}, {"PointMVSNet.num_threads", "1"}}}}};
Parsed Parse(std::vector<std::string> words, const OptionPresets* presets = nullptr) {
  namespace po = boost::program_options;
  Parsed parsed;
  po::options_description options("Options");
  // clang-format off
  options.add_options()("workspace_path", po::value<std::string>())(
      "image_names", po::value<std::string>(&parsed.image_names)->default_value(""))(
      "PointMVSNet.num_threads", po::value<int>(&parsed.num_threads)->default_value(-1))(
      "PointMVSNet.num_depth_planes", po::value<int>(&parsed.num_depth_planes)->default_value(96))(
      "preset", po::value<std::string>()->default_value("default"));
  // clang-format on
  words.insert(words.begin(), "some_command");
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  try {
    ParseCommandOptions("some_command", "", options, static_cast<int>(argv.size()), argv.data(), presets);
  } catch (const std::exception& error) {
    parsed.error = error.what();
  }
  return parsed;
}

TEST(CommandOptions, StrayArgumentsAreRefused) {
  EXPECT_EQ(Parse({"--workspace_path", "ws", "--image_names", "a.png,b.png"}).error, "");
  // A list written with a space: the second name would be dropped.
  const std::string spaced = Parse({"--workspace_path", "ws", "--image_names", "a.png", "b.png"}).error;
  EXPECT_NE(spaced.find("unexpected argument 'b.png'"), std::string::npos) << spaced;
  EXPECT_NE(Parse({"--workspace_path", "ws", "stray"}).error.find("unexpected argument 'stray'"), std::string::npos);
}

TEST(CommandOptions, PrefixesAreTyposWithTheNearestNameSuggested) {
  EXPECT_EQ(Parse({"--PointMVSNet.num_threads", "3"}).num_threads, 3);
  const std::string prefix = Parse({"--PointMVSNet.num_thread", "3"}).error;
  EXPECT_NE(prefix.find("unknown option --PointMVSNet.num_thread (did you mean --PointMVSNet.num_threads?)"),
            std::string::npos)
      << prefix;
  const std::string typo = Parse({"--PointMVSNet.num_depth_plaens", "3"}).error;
  EXPECT_NE(typo.find("did you mean --PointMVSNet.num_depth_planes?"), std::string::npos) << typo;
  const std::string far = Parse({"--colour", "3"}).error;
  EXPECT_NE(far.find("unknown option --colour"), std::string::npos) << far;
  EXPECT_EQ(far.find("did you mean"), std::string::npos) << far;
}

TEST(CommandOptions, ProjectFilesAreFilesAndTheirKeysAreChecked) {
  TempDir dir;
  EXPECT_NE(Parse({"--project_path", dir.path()}).error.find("names a folder, not a project (.ini) file"),
            std::string::npos);
  const std::string good = dir / "good.ini";
  std::ofstream(good) << "image_names=x.png\n[PointMVSNet]\nnum_threads=2\n";
  const Parsed parsed = Parse({"--project_path", good});
  EXPECT_EQ(parsed.error, "");
  EXPECT_EQ(parsed.image_names, "x.png");
  EXPECT_EQ(parsed.num_threads, 2);
  const std::string bad = dir / "bad.ini";
  std::ofstream(bad) << "[PointMVSNet]\nnum_thread=2\n";
  const std::string error = Parse({"--project_path", bad}).error;
  EXPECT_NE(error.find(bad + ": unknown option PointMVSNet.num_thread (did you mean --PointMVSNet.num_threads?)"),
            std::string::npos)
      << error;
  // A malformed line and a value of the wrong type name the file too.
  const std::string malformed = dir / "malformed.ini";
  std::ofstream(malformed) << "[PointMVSNet\nnum_threads=2\n";
  const std::string malformed_error = Parse({"--project_path", malformed}).error;
  EXPECT_EQ(malformed_error.rfind(malformed + ": ", 0), 0u) << malformed_error;
  const std::string wrong_type = dir / "wrong_type.ini";
  std::ofstream(wrong_type) << "[PointMVSNet]\nnum_threads=two\n";
  const std::string type_error = Parse({"--project_path", wrong_type}).error;
  EXPECT_EQ(type_error.rfind(wrong_type + ": ", 0), 0u) << type_error;
  EXPECT_NE(type_error.find("num_threads"), std::string::npos) << type_error;
}

// Found by fuzzing project files: boost's what() substitutes the value into its message until no placeholder is
// left, so a value holding one ("%value%") hung the run, on the command line as in a project file.
TEST(CommandOptions, APlaceholderInAValueDoesNotHangTheError) {
  TempDir dir;
  const std::string path = dir / "percent.ini";
  std::ofstream(path) << "[PointMVSNet]\nnum_threads=argument ('%value%')\n";
  const std::string error = Parse({"--project_path", path}).error;
  EXPECT_EQ(error, path + ": the value of PointMVSNet.num_threads is not valid") << error;
  boost::program_options::invalid_option_value value_error("%value%");
  value_error.set_option_name("--PointMVSNet.num_threads");
  EXPECT_NE(ProgramOptionsMessage(value_error, true).find("PointMVSNet.num_threads is not valid"), std::string::npos);
  boost::program_options::invalid_option_value plain("2x");
  plain.set_option_name("--PointMVSNet.num_threads");
  EXPECT_NE(ProgramOptionsMessage(plain, false).find("'2x'"), std::string::npos);  // boost's own words otherwise
}

TEST(CommandOptions, APresetFillsTheOptionsNotGivenAndGivenOnesWin) {
  const Parsed defaults = Parse({}, &kTestPresets);
  EXPECT_EQ(defaults.error, "");
  EXPECT_EQ(defaults.num_depth_planes, 96);
  EXPECT_EQ(defaults.num_threads, -1);
  const Parsed small = Parse({"--preset", "small"}, &kTestPresets);
  EXPECT_EQ(small.error, "");
  EXPECT_EQ(small.num_depth_planes, 32);
  EXPECT_EQ(small.num_threads, 1);
  // A value given on the command line, before or after the preset, is kept; the preset's others still apply.
  for (const auto& words : {std::vector<std::string>{"--preset", "small", "--PointMVSNet.num_threads", "2"},
                            std::vector<std::string>{"--PointMVSNet.num_threads", "2", "--preset", "small"}}) {
    const Parsed given = Parse(words, &kTestPresets);
    EXPECT_EQ(given.error, "");
    EXPECT_EQ(given.num_threads, 2);
    EXPECT_EQ(given.num_depth_planes, 32);
  }
  // So is one of the project file, which may also choose the preset.
  TempDir dir;
  const std::string ini = dir / "project.ini";
  std::ofstream(ini) << "preset=small\n[PointMVSNet]\nnum_depth_planes=64\n";
  const Parsed from_file = Parse({"--project_path", ini}, &kTestPresets);
  EXPECT_EQ(from_file.error, "");
  EXPECT_EQ(from_file.num_depth_planes, 64);
  EXPECT_EQ(from_file.num_threads, 1);
  const std::string unknown = Parse({"--preset", "tiny"}, &kTestPresets).error;
  EXPECT_NE(unknown.find("some_command: --preset must be default | small, got 'tiny'"), std::string::npos) << unknown;
  // Without presets the selector is an ordinary option.
  EXPECT_EQ(Parse({"--preset", "small"}).num_depth_planes, 96);
}

// This test binary links the product's commands as colmap_pointmvsnet does: the research tools' commands are in
// colmap_pointmvsnet_research only, so the user's binary neither offers nor links them.
TEST(CommandRegistry, TheProductBinaryHoldsTheProductsCommandsOnly) {
  for (const std::string command : {"patch_match_stereo", "geometric_filter", "fusion", "dense", "batch", "train",
                                    "import_depth_maps", "evaluate_cloud", "evaluate_depth", "version"}) {
    EXPECT_EQ(CommandRegistry().count(command), 1u) << command;
  }
  for (const std::string command :
       {"render_scene", "export_real_scene", "evaluate_network", "benchmark_network", "render_figure"}) {
    EXPECT_EQ(CommandRegistry().count(command), 0u) << command << " is a research tool";
  }
}

}  // namespace
}  // namespace mvs
