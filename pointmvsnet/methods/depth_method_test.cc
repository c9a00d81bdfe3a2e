// SPDX-License-Identifier: BSD-3-Clause
// The method registry: both methods are there by name, an unknown name lists them, and the plane sweep runs
// through the interface with the network's image scaling.
#include "pointmvsnet/methods/depth_method.h"
#include "pointmvsnet/methods/method_options_section.h"

#include "pointmvsnet/methods/plane_sweep_method.h"
#include "pointmvsnet/methods/point_mvsnet_method.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <utility>

namespace mvs {
namespace {

// A method's options group is held by its type: what is set reads back, a group never set reads as its defaults,
// and groups do not see each other.
TEST(DepthMethod, OptionsGroupsAreHeldByTheirType) {
  struct ThirdMethodOptions {
    int planes = 3;
  };
  DepthMethodOptions options;
  EXPECT_EQ(options.Get<ThirdMethodOptions>().planes, 3);
  options.Set(ThirdMethodOptions{7});
  PlaneSweepMethodOptions sweep;
  sweep.sweep.num_planes = 64;
  options.Set(sweep);
  EXPECT_EQ(options.Get<ThirdMethodOptions>().planes, 7);
  EXPECT_EQ(options.Get<PlaneSweepMethodOptions>().sweep.num_planes, 64);
  EXPECT_TRUE(options.Get<PointMVSNetMethodOptions>().weights_path.empty());
  options.Set(ThirdMethodOptions{9});  // replaced, not added
  EXPECT_EQ(options.Get<ThirdMethodOptions>().planes, 9);
  // A copy changed in place leaves the options it was copied from as they were, and the other way round.
  DepthMethodOptions copy = options;
  copy.Mutable<ThirdMethodOptions>().planes = 11;
  options.Mutable<PlaneSweepMethodOptions>().num_planes = 32;
  EXPECT_EQ(options.Get<ThirdMethodOptions>().planes, 9);
  EXPECT_EQ(copy.Get<ThirdMethodOptions>().planes, 11);
  EXPECT_EQ(copy.Get<PlaneSweepMethodOptions>().num_planes, -1);
  EXPECT_EQ(options.Get<PlaneSweepMethodOptions>().sweep.num_planes, 64);  // the rest of the group kept
}

// A method's own options: parsed into its group (which later copies of the options carry), written as text for its
// record, with their defaults in --help; a second section of one method, or one section name for two, is refused.
struct TestSweepOptions {
  int num_planes = 12;
  double share = 0.25;
  bool fine = false;
  std::string mode = "a";
};
void DeclareTestSweepOptions(MethodOptions<TestSweepOptions>* options) {
  options->Add("num_planes", &TestSweepOptions::num_planes, "planes");
  options->Add("share", &TestSweepOptions::share, "a share");
  options->Add("fine", &TestSweepOptions::fine, "a flag");
  options->Add("mode", &TestSweepOptions::mode, "a word");
}
MVS_REGISTER_METHOD_OPTIONS(TestSweepOptions, "test_sweep", "TestSweep", DeclareTestSweepOptions);

TEST(DepthMethod, AMethodsOwnOptionsAreParsedIntoItsGroupAndRecorded) {
  namespace po = boost::program_options;
  DepthMethodOptions values;
  po::options_description options("Options");
  AddMethodOptions(&options, &values);
  std::ostringstream help;
  help << options;
  EXPECT_NE(help.str().find("Method test_sweep (--TestSweep.*)"), std::string::npos) << help.str();
  EXPECT_NE(help.str().find("--TestSweep.share arg (=0.25)"), std::string::npos) << help.str();
  EXPECT_NE(help.str().find("--PlaneSweep.num_planes arg (=-1)"), std::string::npos) << help.str();
  const char* argv[] = {"x", "--TestSweep.num_planes", "30", "--TestSweep.fine", "1", "--TestSweep.mode", "b"};
  po::variables_map parsed;
  po::store(po::parse_command_line(7, argv, options), parsed);
  po::notify(parsed);
  const DepthMethodOptions copy = values;
  EXPECT_EQ(copy.Get<TestSweepOptions>().num_planes, 30);
  EXPECT_TRUE(copy.Get<TestSweepOptions>().fine);
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"TestSweep.num_planes", "30"}, {"TestSweep.share", "0.25"}, {"TestSweep.fine", "1"}, {"TestSweep.mode", "b"}};
  EXPECT_EQ(MethodOptionValues("test_sweep", copy), expected);
  EXPECT_TRUE(MethodOptionValues("plane_sweep", copy).empty());   // the pipeline records the sweep's options itself
  EXPECT_TRUE(MethodOptionValues("point_mvsnet", copy).empty());  // declares none here
  MethodOptionsSection again;
  again.method = "test_sweep";
  again.section = "Other";
  EXPECT_THROW(RegisterMethodOptionsSection(again), std::logic_error);
  again.method = "other_method";
  again.section = "TestSweep";
  EXPECT_THROW(RegisterMethodOptionsSection(again), std::logic_error);
}

TEST(DepthMethod, BothMethodsAreRegisteredByName) {
  const std::vector<std::string> names = DepthMethodNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "point_mvsnet"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "plane_sweep"), names.end());
  EXPECT_TRUE(IsDepthMethod("plane_sweep"));
  EXPECT_FALSE(IsDepthMethod("patch_match"));
  try {
    CreateDepthMethod("patch_match", {});
    FAIL() << "an unknown method must throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("known: plane_sweep, point_mvsnet"), std::string::npos) << error.what();
  }
}

// The pipeline asks these in place of the names: the network learns and loads weights, the sweep sweeps planes.
TEST(DepthMethod, EachMethodSaysWhatItIs) {
  EXPECT_TRUE(DepthMethodTraitsOf("point_mvsnet").learned);
  EXPECT_FALSE(DepthMethodTraitsOf("point_mvsnet").sweeps_planes);
  EXPECT_FALSE(DepthMethodTraitsOf("plane_sweep").learned);
  EXPECT_TRUE(DepthMethodTraitsOf("plane_sweep").sweeps_planes);
  EXPECT_THROW(DepthMethodTraitsOf("patch_match"), std::invalid_argument);
}

TEST(DepthMethod, TheNetworkWithoutItsWeightsFileIsAClearError) {
  DepthMethodOptions options;
  PointMVSNetMethodOptions network;
  network.weights_path = "/nonexistent/net.weights";
  options.Set(network);
  try {
    CreateDepthMethod("point_mvsnet", options);
    FAIL() << "a missing weights file must throw";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/net.weights: weights file not found"), std::string::npos);
  }
}

TEST(DepthMethod, PlaneSweepThroughTheInterfaceFindsAFrontoParallelPlane) {
  // A random texture on a plane at depth 2, seen by two cameras 0.2 apart.
  cv::Mat texture(96, 128, CV_8UC3);
  cv::randu(texture, cv::Scalar::all(0), cv::Scalar::all(255));
  Eigen::Matrix3d K;
  K << 100, 0, 64, 0, 100, 48, 0, 0, 1;
  PinholeCamera camera;
  camera.width = 128;
  camera.height = 96;
  camera.K = K;
  InputView reference{camera, texture};
  // The source camera sits at x = 0.2: a point (X, Y, 2) projects 100 * 0.2 / 2 = 10 pixels to the left.
  cv::Mat shifted(texture.size(), texture.type(), cv::Scalar::all(0));
  texture(cv::Rect(10, 0, 118, 96)).copyTo(shifted(cv::Rect(0, 0, 118, 96)));
  camera.t = Eigen::Vector3d(-0.2, 0, 0);
  InputView source{camera, shifted};
  DepthMethodOptions options;
  PlaneSweepMethodOptions sweep;
  sweep.sweep.num_planes = 64;
  options.Set(sweep);
  const auto method = CreateDepthMethod("plane_sweep", options);
  EXPECT_NE(method->Description().find("64 planes"), std::string::npos);
  EXPECT_FALSE(method->RefinedPhotometrically());  // its own NCC needs no second NCC search
  const DepthEstimate estimate = method->Estimate(reference, {source}, 1.0, 4.0);
  ASSERT_EQ(estimate.width, 128);
  ASSERT_EQ(estimate.height, 96);
  int near_two = 0, valid = 0;
  for (int r = 10; r < 86; ++r) {
    for (int c = 20; c < 100; ++c) {
      const float d = estimate.DepthAt(c, r);
      valid += d > 0;
      near_two += std::abs(d - 2.0f) < 0.1f;
    }
  }
  EXPECT_GT(near_two, valid * 8 / 10) << near_two << " of " << valid;
}

}  // namespace
}  // namespace mvs
