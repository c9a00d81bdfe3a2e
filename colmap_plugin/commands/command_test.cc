// The parsing and checks the commands share.
#include "colmap_plugin/commands/command.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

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

}  // namespace
}  // namespace mvs
