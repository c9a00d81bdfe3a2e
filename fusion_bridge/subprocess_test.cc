// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/subprocess.h"

#include <gtest/gtest.h>

namespace mvs {
namespace {

TEST(RunSubprocess, CapturesStdoutStderrAndTheExitStatus) {
  std::string streamed;
  SubprocessOptions options;
  options.on_output = [&](const std::string& chunk) { streamed += chunk; };
  const SubprocessResult result = RunSubprocess({"sh", "-c", "echo to-stdout; echo to-stderr >&2; exit 3"}, options);
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_EQ(result.signal, 0);
  EXPECT_FALSE(result.Succeeded());
  EXPECT_NE(result.output.find("to-stdout"), std::string::npos);
  EXPECT_NE(result.output.find("to-stderr"), std::string::npos);
  EXPECT_EQ(streamed, result.output);
}

TEST(RunSubprocess, ReportsTheSignalOfAnAbort) {
  const SubprocessResult result = RunSubprocess({"sh", "-c", "echo dying; kill -ABRT $$"});
  EXPECT_EQ(result.signal, 6);
  EXPECT_EQ(result.exit_code, 134);
  EXPECT_EQ(result.OutputTail(), "dying");
}

TEST(RunSubprocess, KeepsTheTailOfLongOutput) {
  SubprocessOptions options;
  options.max_output_bytes = 1000;
  const SubprocessResult result = RunSubprocess({"sh", "-c", "seq 1 5000"}, options);
  EXPECT_TRUE(result.Succeeded());
  EXPECT_TRUE(result.output_truncated);
  EXPECT_LE(result.output.size(), 1000u);
  EXPECT_EQ(result.OutputTail(2), "4999\n5000");
}

TEST(RunSubprocess, MeasuresTheWallTime) {
  const SubprocessResult result = RunSubprocess({"sh", "-c", "sleep 0.3"});
  EXPECT_GE(result.seconds, 0.3);
  EXPECT_LT(result.seconds, 5.0);
}

TEST(RunSubprocess, MissingProgramIsAClearError) {
  try {
    RunSubprocess({"/nonexistent/colmap", "help"});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/colmap"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mvs
