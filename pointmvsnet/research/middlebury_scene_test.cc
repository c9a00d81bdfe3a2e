// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/research/middlebury_scene.h"

#include "colmap_plugin/formats/sparse_model.h"
#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace mvs {
namespace {

std::string ParLine(const std::string& name, const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double fx = 1520.4) {
  std::ostringstream line;
  line.precision(17);
  line << name << " " << fx << " 0 302.32 0 1525.9 246.87 0 0 1";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) line << " " << R(r, c);
  line << " " << t.x() << " " << t.y() << " " << t.z();
  return line.str();
}

class MiddleburyScene : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(data_);
    for (const char* name : {"a.png", "b.png"}) cv::imwrite(data_ + "/" + name, cv::Mat(30, 40, CV_8UC3, 128));
    R_a_ = Eigen::AngleAxisd(2.5, Eigen::Vector3d(0.3, -0.9, 0.2).normalized()).toRotationMatrix();  // w < 0 branch
    R_b_ = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 0, 0)).toRotationMatrix();
  }
  void WritePar(const std::string& second_line) {
    std::ofstream(data_ + "/scene_par.txt") << "2\n" << ParLine("a.png", R_a_, t_a_) << "\n" << second_line << "\n";
  }
  TempDir dir_;
  const std::string data_ = dir_ / "data", out_ = dir_ / "scene";
  Eigen::Matrix3d R_a_, R_b_;
  const Eigen::Vector3d t_a_{-0.07, 0.02, 0.61}, t_b_{0.1, -0.2, 0.5};
};

TEST_F(MiddleburyScene, PosesAndTheCameraComeThroughExactly) {
  WritePar(ParLine("b.png", R_b_, t_b_));
  const mvs::MiddleburyScene scene = ImportMiddleburyScene(data_, out_);
  EXPECT_EQ(scene.num_images, 2);
  EXPECT_EQ(scene.width, 40);
  EXPECT_EQ(scene.height, 30);
  const SparseModel model = ReadSparseModelText(out_ + "/sparse");
  ASSERT_EQ(model.cameras.size(), 1u);
  EXPECT_EQ(model.cameras.at(1).params, (std::vector<double>{1520.4, 1525.9, 302.32, 246.87}));
  ASSERT_EQ(model.images.size(), 2u);
  EXPECT_EQ(model.images.at(1).name, "a.png");
  EXPECT_LT((model.images.at(1).R() - R_a_).norm(), 1e-12);
  EXPECT_LT((model.images.at(1).tvec - t_a_).norm(), 1e-15);
  EXPECT_LT((model.images.at(2).R() - R_b_).norm(), 1e-12);
  EXPECT_TRUE(model.points3D.empty());
  EXPECT_TRUE(std::filesystem::exists(out_ + "/images/b.png"));
}

TEST_F(MiddleburyScene, BadLinesAreNamed) {
  const auto error_of = [&](const std::string& second_line) -> std::string {
    WritePar(second_line);
    try {
      ImportMiddleburyScene(data_, out_);
    } catch (const std::runtime_error& error) {
      return error.what();
    }
    return "";
  };
  EXPECT_NE(error_of("b.png 1 2 3").find("scene_par.txt: line 3: expected 22 fields"), std::string::npos);
  EXPECT_NE(error_of(ParLine("b.png", R_b_, t_b_, 1400)).find("line 3: intrinsics differ"), std::string::npos);
  EXPECT_NE(error_of(ParLine("b.png", 2 * R_b_, t_b_)).find("line 3: R is not a rotation"), std::string::npos);
  EXPECT_NE(error_of(ParLine("c.png", R_b_, t_b_)).find("cannot read the image"), std::string::npos);
  std::filesystem::remove(data_ + "/scene_par.txt");
  EXPECT_THROW(ImportMiddleburyScene(data_, out_), std::runtime_error);
}

}  // namespace
}  // namespace mvs
