// SPDX-License-Identifier: BSD-3-Clause
// The evaluate_network command: with the shipped weights it writes the per-iteration table (coarse, every flow
// iteration, the plane-sweep baseline, the filtered rows) for held-out synthetic views, the trained network is
// far better than chance on them, loose depth ranges are drawn when asked and named in the table's note, and
// the coarse stage's input limit changes its grid.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/testing/run_command.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/sparse_model.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "pointmvsnet/training/testing/real_sample_folder.h"
#include "pointmvsnet/training/training_data.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace mvs {
namespace {

int RunEvaluateNetwork(std::vector<std::string> args) {
  args.insert(args.begin(), "evaluate_network");
  return RunCommand(std::move(args));
}

// Two small synthetic validation views, no TUM pairs, and `extra`.
int RunEvaluate(const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"--Evaluate.num_samples",         "2",   "--Evaluate.image_width", "192",
                                   "--Evaluate.image_height",        "128", "--Evaluate.tum_pairs",   "0",
                                   "--Evaluate.tum_multiview_views", "0",   "--Evaluate.split",       "validation"};
  args.insert(args.end(), extra.begin(), extra.end());
  return RunEvaluateNetwork(args);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Column `column` (0 = stage name) of the table row that starts with "| <stage> |".
// The share of the ground-truth pixels (%) that the note of the table at the start of `table` gives.
double SeenShare(const std::string& table) {
  const std::string before = "within 1.0 % of its own ground truth): ";
  const size_t share = table.find(before);
  if (share == std::string::npos) {
    ADD_FAILURE() << "no seen share in\n" << table;
    return -1;
  }
  return std::stod(table.substr(share + before.size()));
}

double Cell(const std::string& table, const std::string& stage, int column) {
  std::istringstream lines(table);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| " + stage + " |", 0) != 0) continue;
    std::vector<std::string> cells;
    std::istringstream row(line.substr(1));
    for (std::string cell; std::getline(row, cell, '|');) cells.push_back(cell);
    return std::stod(cells.at(column));
  }
  ADD_FAILURE() << "no row " << stage << " in\n" << table;
  return -1;
}

TEST(EvaluateNetworkCommand, TableOfEveryStageWithTheBaselineAndLooseRanges) {
  TempDir dir;
  const std::string tight = dir / "tight.md", loose = dir / "loose.md";
  const std::string dump = dir / "dump";
  ASSERT_EQ(RunEvaluate({"--output_path", tight, "--Evaluate.dump_path", dump}), 0);
  ASSERT_EQ(RunEvaluate({"--output_path", loose, "--Evaluate.max_far_stretch", "3", "--Evaluate.min_near_stretch",
                         "0.6", "--Evaluate.drop_worst_sources", "0"}),
            0);
  const std::string a = ReadFile(tight), b = ReadFile(loose);
  EXPECT_NE(a.find("x0.75 / x1.25."), std::string::npos) << a;
  EXPECT_NE(b.find("x0.6-0.75 / x1.25-3 (drawn per view)"), std::string::npos) << b;
  // The note says how the variance treats the sources: as the shipped weights were trained, or as overridden.
  const std::string left_out = "leaves out the 1 worst-matching source(s) per sample";
  EXPECT_NE(a.find(left_out), std::string::npos) << a;
  EXPECT_EQ(b.find("leaves out"), std::string::npos) << b;
  // Columns: stage, map, mean / range, median / range, mean / depth, within 0.5 %, 1 %, 2 %, completeness,
  // s / view.
  for (const std::string& stage : {"coarse", "flow_1", "flow_2", "flow_3", "plane sweep NCC", "flow_3, filtered"}) {
    EXPECT_GE(Cell(a, stage, 7), 0.0) << stage;
    EXPECT_LE(Cell(a, stage, 7), 1.0) << stage;
    EXPECT_GT(Cell(a, stage, 4), 0.0) << stage;
  }
  // Chance (a uniform draw over the depth range) puts a few % of the pixels within 2 % of the true depth; the
  // shipped weights put most of them there, and refine the coarse map.
  EXPECT_GT(Cell(a, "flow_3", 7), 0.4);
  EXPECT_GT(Cell(a, "flow_3", 6), Cell(a, "coarse", 6));
  EXPECT_LT(Cell(a, "flow_3", 3), Cell(a, "coarse", 3));
  EXPECT_DOUBLE_EQ(Cell(a, "flow_3", 8), 1.0);  // the network answers every pixel

  // The second table scores the same maps where a source sees the surface, and says how much that is.
  const size_t seen_table = a.find("### Synthetic validation scenes, pixels a source sees");
  ASSERT_NE(seen_table, std::string::npos) << a;
  const std::string seen = a.substr(seen_table);
  const double seen_percent = SeenShare(seen);
  EXPECT_GT(seen_percent, 50.0);
  EXPECT_LE(seen_percent, 100.0);
  EXPECT_DOUBLE_EQ(Cell(seen, "flow_3", 8), 1.0);
  EXPECT_NE(Cell(seen, "coarse", 2), Cell(a, "coarse", 2));  // other pixels, other errors
  // The third table: where every source sees the surface, a subset of the second's pixels.
  const size_t all_table = a.find("### Synthetic validation scenes, pixels every source sees");
  ASSERT_NE(all_table, std::string::npos) << a;
  const std::string all = a.substr(all_table);
  const double all_percent = SeenShare(all);
  EXPECT_GT(all_percent, 10.0);
  EXPECT_LT(all_percent, seen_percent);
  EXPECT_NE(Cell(all, "coarse", 2), Cell(seen, "coarse", 2));
  // The miss budget of flow_3: its classes add up to the misses the first table counts (1 - within 1 %).
  const size_t budget_table = a.find("### Synthetic validation scenes, where flow_3 misses");
  ASSERT_NE(budget_table, std::string::npos) << a;
  const size_t all_row = a.find("| all | 100.0 % | ", budget_table);
  ASSERT_NE(all_row, std::string::npos) << a.substr(budget_table);
  const double missed_percent = std::stod(a.substr(all_row + std::string("| all | 100.0 % | ").size()));
  EXPECT_NEAR(missed_percent, 100.0 * (1.0 - Cell(a, "flow_3", 6)), 0.1);
  EXPECT_NE(a.find("| no source sees them | ", budget_table), std::string::npos);
  // The same views with looser ranges: other planes, other errors.
  EXPECT_NE(Cell(b, "coarse", 2), Cell(a, "coarse", 2));

  // The dump: per view the image, the truth, the unseen mask, both depths and both error maps, at image size;
  // the raw maps as COLMAP .bin at their own resolutions, and the depth range.
  std::vector<std::string> dumped, raw_maps, ranges;
  for (const auto& entry : std::filesystem::directory_iterator(dump)) {
    const std::string path = entry.path().string(), extension = entry.path().extension().string();
    (extension == ".png" ? dumped : extension == ".bin" ? raw_maps : ranges).push_back(path);
  }
  EXPECT_EQ(dumped.size(), 2u * 7u);
  EXPECT_EQ(raw_maps.size(), 2u * 9u);
  ASSERT_EQ(ranges.size(), 2u);
  for (const std::string& range_path : ranges) {
    const std::string stem = range_path.substr(0, range_path.size() - std::string("_depth_range.txt").size());
    std::ifstream range(range_path);
    double depth_min = 0, depth_max = 0;
    ASSERT_TRUE(range >> depth_min >> depth_max) << range_path;
    EXPECT_GT(depth_min, 0.0);
    EXPECT_GT(depth_max, depth_min);
    const MatFile truth = ReadMatFile(stem + "_truth.bin", 1), network = ReadMatFile(stem + "_network.bin", 1);
    const MatFile coarse = ReadMatFile(stem + "_coarse.bin", 1), sweep = ReadMatFile(stem + "_sweep.bin", 1);
    EXPECT_EQ(truth.width(), 192);
    EXPECT_EQ(network.width(), 96);  // the last iteration's resolution, 1/2
    EXPECT_EQ(coarse.width(), 24);   // 1/8
    EXPECT_EQ(sweep.width(), 192);
    EXPECT_EQ(ReadMatFile(stem + "_network_flow_confidence.bin", 1).width(), 96);
    // The numbers are the depths that were scored: most of the network's are within 2 % of the truth.
    int within = 0, valid = 0;
    for (int r = 0; r < network.height(); ++r)
      for (int c = 0; c < network.width(); ++c) {
        const float g = truth.at(2 * r, 2 * c, 0);
        if (!(g > 0)) continue;
        ++valid;
        within += std::abs(network.at(r, c, 0) - g) < 0.02f * g;
        EXPECT_GE(network.at(r, c, 0), depth_min * 0.999);
        EXPECT_LE(network.at(r, c, 0), depth_max * 1.001);
      }
    EXPECT_GT(within, 0.4 * valid) << stem;
  }
  for (const std::string& path : dumped) {
    const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(image.empty()) << path;
    EXPECT_EQ(image.size(), cv::Size(192, 128)) << path;
  }
  int error_maps = 0;
  for (const std::string& path : dumped) {
    if (path.find("_network_error.png") == std::string::npos) continue;
    ++error_maps;
    cv::Mat gray;
    cv::cvtColor(cv::imread(path), gray, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(gray == 0), 0.2 * gray.total()) << path;  // many pixels within 1 % (black)
  }
  EXPECT_EQ(error_maps, 2);

  EXPECT_THROW(RunEvaluate({"--Evaluate.max_far_stretch", "1.1"}), std::invalid_argument);

  // The coarse stage on images decimated to at most 96 px: its map is 1/16 of the input, the last iteration's
  // is still 1/2, and the note says so.
  const std::string decimated = dir / "decimated.md";
  ASSERT_EQ(RunEvaluate({"--output_path", decimated, "--Evaluate.coarse_max_image_size", "96"}), 0);
  const std::string c = ReadFile(decimated);
  EXPECT_NE(c.find("| coarse | 12x8 |"), std::string::npos) << c;
  EXPECT_NE(c.find("| flow_3 | 96x64 |"), std::string::npos) << c;
  EXPECT_NE(c.find("coarse stage on images decimated to at most 96 px"), std::string::npos) << c;
  EXPECT_NE(a.find("| coarse | 24x16 |"), std::string::npos) << a;  // 192 px is under the default limit
  EXPECT_THROW(RunEvaluate({"--Evaluate.coarse_max_image_size", "32"}), std::invalid_argument);

  // The network's planes in inverse depth: other planes, and the note names them. The sweep's planes have an
  // option of their own (even in inverse depth by default, as patch_match_stereo's).
  const std::string inverse = dir / "inverse.md";
  ASSERT_EQ(RunEvaluate({"--output_path", inverse, "--Evaluate.depth_spacing", "inverse"}), 0);
  const std::string d = ReadFile(inverse);
  EXPECT_NE(d.find("D = 48 planes in inverse depth"), std::string::npos) << d;
  EXPECT_NE(a.find("the plane sweep's planes even in inverse depth, windows of 3 % of the image's side"),
            std::string::npos)
      << a;
  EXPECT_NE(Cell(d, "coarse", 2), Cell(a, "coarse", 2));
  EXPECT_EQ(Cell(d, "plane sweep NCC", 2), Cell(a, "plane sweep NCC", 2));
  const std::string even = dir / "even.md";
  ASSERT_EQ(RunEvaluate({"--output_path", even, "--Evaluate.sweep_inverse_depth", "0"}), 0);
  const std::string e = ReadFile(even);
  EXPECT_NE(e.find("the plane sweep's planes even in depth"), std::string::npos) << e;
  EXPECT_NE(Cell(e, "plane sweep NCC", 2), Cell(a, "plane sweep NCC", 2));
  EXPECT_EQ(Cell(e, "coarse", 2), Cell(a, "coarse", 2));
  EXPECT_THROW(RunEvaluate({"--Evaluate.depth_spacing", "log"}), std::invalid_argument);
}

// A pair in the TUM folder layout (images/, gt_depth/ in mm, sparse/ as COLMAP text) made from a rendered
// facade sample, with the source pose turned by `error_deg` about its centre, as a mis-registered pose would be.
void WriteTumStylePair(const std::string& root, double error_deg) {
  RealSampleFolderOptions options;
  options.turn_deg = error_deg;
  WriteRealSampleFolder(root + "/rgbd_000", RenderedFacadeSample(192, 128, 2, 11), 0, 1, options);
}

// The number after `key` in `text`.
double NumberAfter(const std::string& text, const std::string& key) {
  const size_t at = text.find(key);
  if (at == std::string::npos) {
    ADD_FAILURE() << "no '" << key << "' in\n" << text;
    return -1;
  }
  return std::stod(text.substr(at + key.size()));
}

TEST(EvaluateNetworkCommand, RegistersTumSourcePosesToTheImages) {
  TempDir dir;
  const std::string root = dir / "tum";
  WriteTumStylePair(root, 0.8);
  const std::string registered = dir / "registered.md", given = dir / "given.md";
  const std::vector<std::string> tum = {"--Evaluate.num_samples",         "0", "--Evaluate.tum_path",           root,
                                        "--Evaluate.tum_pairs",           "1", "--Evaluate.tum_max_image_size", "192",
                                        "--Evaluate.tum_multiview_views", "0"};
  std::vector<std::string> args = tum;
  args.insert(args.end(), {"--output_path", registered});
  ASSERT_EQ(RunEvaluateNetwork(args), 0);
  args = tum;
  args.insert(args.end(), {"--output_path", given, "--Evaluate.tum_register_poses", "0"});
  ASSERT_EQ(RunEvaluateNetwork(args), 0);
  const std::string a = ReadFile(registered), b = ReadFile(given);
  // The registration undoes the turn, and the stereo scores improve with it.
  // (Rotation and a sideways shift trade off a little on a 192x128 pair: it turns back about as far.)
  EXPECT_NEAR(NumberAfter(a, "median change "), 0.8, 0.3) << a;
  EXPECT_LT(NumberAfter(a, "-> "), NumberAfter(a, "median residual "));
  EXPECT_NE(b.find("Source poses as given"), std::string::npos) << b;
  // Columns: stage, map, mean / range, median / range, mean / depth, within 1, 2, 5, 10, 25 %, ...
  EXPECT_GT(Cell(a, "plane sweep NCC", 6), Cell(b, "plane sweep NCC", 6) + 0.1);
  EXPECT_GT(Cell(a, "flow_3", 6), Cell(b, "flow_3", 6) + 0.1);
  EXPECT_NE(a.find("### TUM RGB-D pairs, pixels the source sees"), std::string::npos);
}

TEST(EvaluateNetworkCommand, ScoresRealMultiViewScenesMergedFromPairsThatShareAFrame) {
  TempDir dir;
  const std::string root = dir / "tum";
  const TrainingSample sample = RenderedFacadeSample(192, 128, 3, 11);
  WriteRealSampleFolder(root + "/rgbd_000", sample, 0, 1);
  WriteRealSampleFolder(root + "/rgbd_001", sample, 1, 2);  // frame 1 again: one scene of three frames
  const std::string out = dir / "multiview.md";
  ASSERT_EQ(RunEvaluateNetwork({"--Evaluate.num_samples", "0", "--Evaluate.tum_pairs", "0", "--Evaluate.tum_path", root,
                                "--Evaluate.tum_max_image_size", "192", "--output_path", out}),
            0);
  const std::string a = ReadFile(out);
  EXPECT_NE(a.find("### TUM RGB-D multi-view scenes (real images)"), std::string::npos) << a;
  EXPECT_NE(a.find("of 1 real multi-view scenes"), std::string::npos) << a;
  EXPECT_EQ(a.find("### TUM RGB-D pairs (real images)"), std::string::npos);
  // A rendered facade with exact truth: the sweep over two sources finds most pixels within 10 %.
  EXPECT_GT(Cell(a, "plane sweep NCC", 8), 0.5) << a;
  EXPECT_GT(Cell(a, "flow_3", 8), 0.0) << a;
  // One pair alone makes no multi-view scene: a clear error, not an empty table.
  std::filesystem::remove_all(root + "/rgbd_001");
  EXPECT_THROW(RunEvaluateNetwork({"--Evaluate.num_samples", "0", "--Evaluate.tum_pairs", "0", "--Evaluate.tum_path",
                                   root, "--Evaluate.tum_max_image_size", "192"}),
               std::runtime_error);
}

}  // namespace
}  // namespace mvs
