// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/research/known_pose_sfm.h"

#include "colmap_plugin/formats/workspace.h"
#include "fusion_bridge/subprocess.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mvs {
namespace {

namespace fs = std::filesystem;

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

// The scene's known model (cameras.txt, images.txt) after checking it has one PINHOLE camera; throws
// std::invalid_argument naming the file.
SparseModel ReadKnownModel(const std::string& scene_path) {
  const fs::path sparse = fs::path(scene_path) / "sparse";
  const std::string cameras = (sparse / "cameras.txt").string(), images = (sparse / "images.txt").string();
  if (!fs::is_regular_file(cameras) || !fs::is_regular_file(images))
    throw std::invalid_argument(sparse.string() + ": needs cameras.txt and images.txt (the known poses)");
  SparseModel model;
  model.cameras = ParseCamerasText(ReadFileContents(cameras), cameras);
  model.images = ParseImagesText(ReadFileContents(images), images);
  if (model.cameras.size() != 1)
    throw std::invalid_argument(cameras + ": expected exactly one camera, found " +
                                std::to_string(model.cameras.size()));
  const Camera& camera = model.cameras.begin()->second;
  if (camera.model != CameraModel::kPinhole)
    throw std::invalid_argument(cameras + ": expected a PINHOLE camera, found " + CameraModelName(camera.model));
  return model;
}

// The options' own checks (KnownPoseSfmOptions::Check without reading the scene's model).
void CheckOptions(const KnownPoseSfmOptions& o) {
  if (o.scene_path.empty()) throw std::invalid_argument("triangulate_known_poses: --scene_path is empty");
  if (o.output_path.empty()) throw std::invalid_argument("triangulate_known_poses: --output_path is empty");
  if (fs::weakly_canonical(o.scene_path) == fs::weakly_canonical(o.output_path))
    throw std::invalid_argument("triangulate_known_poses: --output_path must differ from --scene_path");
  if (!fs::is_directory(fs::path(o.scene_path) / "images"))
    throw std::invalid_argument(o.scene_path + "/images: no such folder (expected a scene with known poses)");
  if (o.sift_max_num_features < 1)
    throw std::invalid_argument("triangulate_known_poses: --SiftExtraction.max_num_features must be at least 1");
}

class Steps {
 public:
  Steps(const KnownPoseSfmOptions& options, const fs::path& sfm)
      : options_(options), sfm_(sfm), start_(std::chrono::steady_clock::now()) {}

  double Elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

  // Runs one COLMAP step with its log in sfm/<step>.log; throws with the log's end when it fails.
  void Colmap(const std::string& step, const std::string& title, std::vector<std::string> arguments) const {
    std::cout << "== " << title << std::endl;
    arguments.insert(arguments.begin(), {options_.colmap_path, step});
    const SubprocessResult result = RunSubprocess(arguments);
    const fs::path log = sfm_ / (step + ".log");
    std::ofstream(log) << result.output;
    if (!result.Succeeded()) {
      throw std::runtime_error(step + " failed (exit " + std::to_string(result.exit_code) + ", log: " + log.string() +
                               "):\n" + result.OutputTail(20));
    }
    std::cout << "   done after " << Format("%.0f", Elapsed()) << " s" << std::endl;
  }

 private:
  const KnownPoseSfmOptions& options_;
  fs::path sfm_;
  std::chrono::steady_clock::time_point start_;
};

// One value of a query's output on one line; throws naming the database.
std::string SqliteQuery(const KnownPoseSfmOptions& options, const std::string& database, const std::string& query) {
  const SubprocessResult result = RunSubprocess({options.sqlite_path, "-separator", "|", database, query});
  if (!result.Succeeded()) throw std::runtime_error(database + ": " + query + " failed:\n" + result.OutputTail(5));
  return result.output;
}

}  // namespace

void KnownPoseSfmOptions::Check() const {
  CheckOptions(*this);
  ReadKnownModel(scene_path);
}

std::map<std::string, uint32_t> ParseDatabaseImages(const std::string& text, const std::string& source) {
  std::map<std::string, uint32_t> images;
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (line.empty()) continue;
    const size_t bar = line.find('|');
    size_t parsed = 0;
    unsigned long id = 0;
    try {
      if (bar != std::string::npos && bar > 0) id = std::stoul(line.substr(0, bar), &parsed);
    } catch (const std::exception&) {
      parsed = 0;
    }
    if (bar == std::string::npos || parsed != bar || bar + 1 == line.size() || id == 0 || id > UINT32_MAX)
      throw std::runtime_error(source + ": line " + std::to_string(number) + " is not 'image_id|name': " + line);
    if (!images.emplace(line.substr(bar + 1), static_cast<uint32_t>(id)).second)
      throw std::runtime_error(source + ": image " + line.substr(bar + 1) + " listed twice");
  }
  return images;
}

SparseModel KnownPosesWithDatabaseIds(const SparseModel& known, const std::map<std::string, uint32_t>& database_images,
                                      uint32_t database_camera_id) {
  if (known.cameras.size() != 1) throw std::runtime_error("the known model must have exactly one camera");
  SparseModel model;
  Camera camera = known.cameras.begin()->second;
  camera.camera_id = database_camera_id;
  model.cameras[database_camera_id] = camera;
  for (const auto& [id, image] : known.images) {
    const auto found = database_images.find(image.name);
    if (found == database_images.end())
      throw std::runtime_error("image " + image.name + " of the known model is not in the database");
    Image posed;
    posed.image_id = found->second;
    posed.qvec = image.qvec;
    posed.tvec = image.tvec;
    posed.camera_id = database_camera_id;
    posed.name = image.name;
    model.images[posed.image_id] = posed;
  }
  for (const auto& [name, id] : database_images) {
    if (!model.images.count(id)) throw std::runtime_error("database image " + name + " has no known pose");
  }
  return model;
}

KnownPoseSfmReport TriangulateKnownPoses(const KnownPoseSfmOptions& options) {
  CheckOptions(options);
  const SparseModel known = ReadKnownModel(options.scene_path);  // checked once, read once
  // COLMAP's Qt parts must not look for a display (a value the caller set stays).
  ::setenv("QT_QPA_PLATFORM", "offscreen", /*overwrite=*/0);
  const Camera& camera = known.cameras.begin()->second;
  const fs::path output(options.output_path), scene(options.scene_path);
  const fs::path sfm = output / "sfm", database = sfm / "database.db";
  fs::create_directories(sfm);
  fs::remove(database);
  fs::remove_all(sfm / "known_poses");
  fs::remove_all(sfm / "triangulated");
  fs::create_directories(sfm / "known_poses");
  fs::create_directories(sfm / "triangulated");
  const Steps steps(options, sfm);
  const std::string threads = std::to_string(options.num_threads);
  std::ostringstream params;
  params.precision(17);
  params << camera.params[0] << "," << camera.params[1] << "," << camera.params[2] << "," << camera.params[3];

  steps.Colmap(
      "feature_extractor", "feature_extractor (SIFT on CPU, PINHOLE " + params.str() + ")",
      {"--database_path", database.string(), "--image_path", (scene / "images").string(), "--ImageReader.single_camera",
       "1", "--ImageReader.camera_model", "PINHOLE", "--ImageReader.camera_params", params.str(),
       "--SiftExtraction.use_gpu", "0", "--SiftExtraction.max_num_features",
       std::to_string(options.sift_max_num_features), "--SiftExtraction.num_threads", threads});
  steps.Colmap(
      "exhaustive_matcher", "exhaustive_matcher (CPU)",
      {"--database_path", database.string(), "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads", threads});

  // point_triangulator matches the known model's images to the database's by id, not by name.
  const std::map<std::string, uint32_t> database_images = ParseDatabaseImages(
      SqliteQuery(options, database.string(), "SELECT image_id, name FROM images;"), database.string());
  const std::string camera_ids = SqliteQuery(options, database.string(), "SELECT camera_id FROM cameras;");
  std::string camera_id_text = camera_ids;
  while (!camera_id_text.empty() && camera_id_text.back() == '\n') camera_id_text.pop_back();
  const bool one_id = !camera_id_text.empty() && camera_id_text.size() <= 9 &&
                      camera_id_text.find_first_not_of("0123456789") == std::string::npos;
  const unsigned long camera_id = one_id ? std::stoul(camera_id_text) : 0;
  if (camera_id == 0) throw std::runtime_error(database.string() + ": expected one camera, found: " + camera_ids);
  WriteSparseModelText(KnownPosesWithDatabaseIds(known, database_images, static_cast<uint32_t>(camera_id)),
                       (sfm / "known_poses").string());
  std::cout << "== known poses: " << database_images.size() << " images, database camera id " << camera_id << std::endl;

  steps.Colmap("point_triangulator", "point_triangulator (poses and intrinsics fixed)",
               {"--database_path", database.string(), "--image_path", (scene / "images").string(), "--input_path",
                (sfm / "known_poses").string(), "--output_path", (sfm / "triangulated").string(),
                "--Mapper.ba_refine_focal_length", "0", "--Mapper.ba_refine_principal_point", "0",
                "--Mapper.ba_refine_extra_params", "0", "--Mapper.num_threads", threads});
  steps.Colmap("image_undistorter", "image_undistorter -> " + output.string(),
               {"--image_path", (scene / "images").string(), "--input_path", (sfm / "triangulated").string(),
                "--output_path", output.string(), "--output_type", "COLMAP"});

  fs::remove_all(output / "gt");
  if (fs::is_directory(scene / "gt")) fs::copy(scene / "gt", output / "gt", fs::copy_options::recursive);

  const SparseModel dense = ReadSparseModel((output / "sparse").string());
  KnownPoseSfmReport report;
  report.num_images = dense.images.size();
  report.num_points = dense.points3D.size();
  double error_sum = 0;
  for (const auto& [id, point] : dense.points3D) {
    report.num_observations += point.track.size();
    error_sum += point.error;
  }
  report.mean_reprojection_error = report.num_points > 0 ? error_sum / report.num_points : 0;
  report.seconds = steps.Elapsed();
  std::cout << "== dense workspace: " << output.string() << " (images/, sparse/, stereo/"
            << (fs::is_directory(output / "gt") ? ", gt/" : "") << ")\n"
            << "   points3D: " << report.num_points << ", observations: " << report.num_observations
            << ", mean reprojection error: " << Format("%.3f", report.mean_reprojection_error) << " px\n"
            << "   total time: " << Format("%.0f", report.seconds) << " s" << std::endl;
  if (report.num_points == 0)
    throw std::runtime_error("triangulation produced no 3D points (see " + (sfm / "point_triangulator.log").string() +
                             ")");
  return report;
}

}  // namespace mvs
