// SPDX-License-Identifier: BSD-3-Clause
// COLMAP's sparse model written back: cameras, images and points3D as .bin or .txt, each file atomically.
#include "colmap_plugin/formats/option_values.h"
#include "colmap_plugin/formats/sparse_model.h"
#include "colmap_plugin/formats/workspace.h"

#include <filesystem>
#include <limits>
#include <sstream>

namespace mvs {
namespace {

namespace fs = std::filesystem;

// Little-endian bytes in memory (the machines COLMAP runs on), written to the file in one go.
class BinaryWriter {
 public:
  template <typename T>
  void Write(const T& value) {
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void WriteString(const std::string& value) { bytes_.append(value.c_str(), value.size() + 1); }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

}  // namespace

void WriteSparseModelBinary(const SparseModel& model, const std::string& dir) {
  fs::create_directories(dir);
  BinaryWriter cameras;
  cameras.Write<uint64_t>(model.cameras.size());
  for (const auto& [id, camera] : model.cameras) {
    cameras.Write<uint32_t>(camera.camera_id);
    cameras.Write<int32_t>(static_cast<int32_t>(camera.model));
    cameras.Write<uint64_t>(camera.width);
    cameras.Write<uint64_t>(camera.height);
    for (double p : camera.params) cameras.Write<double>(p);
  }
  BinaryWriter images;
  images.Write<uint64_t>(model.images.size());
  for (const auto& [id, image] : model.images) {
    images.Write<uint32_t>(image.image_id);
    for (int k = 0; k < 4; ++k) images.Write<double>(image.qvec[k]);
    for (int k = 0; k < 3; ++k) images.Write<double>(image.tvec[k]);
    images.Write<uint32_t>(image.camera_id);
    images.WriteString(image.name);
    images.Write<uint64_t>(image.points2D.size());
    for (size_t p = 0; p < image.points2D.size(); ++p) {
      images.Write<double>(image.points2D[p].x());
      images.Write<double>(image.points2D[p].y());
      const int64_t point_id = image.point3D_ids.at(p);
      images.Write<uint64_t>(point_id == kInvalidPoint3DId ? std::numeric_limits<uint64_t>::max()
                                                           : static_cast<uint64_t>(point_id));
    }
  }
  BinaryWriter points;
  points.Write<uint64_t>(model.points3D.size());
  for (const auto& [id, point] : model.points3D) {
    points.Write<uint64_t>(point.point3D_id);
    for (int k = 0; k < 3; ++k) points.Write<double>(point.xyz[k]);
    for (int k = 0; k < 3; ++k) points.Write<uint8_t>(point.rgb[k]);
    points.Write<double>(point.error);
    points.Write<uint64_t>(point.track.size());
    for (const auto& element : point.track) {
      points.Write<uint32_t>(element.image_id);
      points.Write<uint32_t>(element.point2D_idx);
    }
  }
  WriteFileAtomically((fs::path(dir) / "cameras.bin").string(), cameras.bytes());
  WriteFileAtomically((fs::path(dir) / "images.bin").string(), images.bytes());
  WriteFileAtomically((fs::path(dir) / "points3D.bin").string(), points.bytes());
}

void WriteSparseModelText(const SparseModel& model, const std::string& dir) {
  fs::create_directories(dir);
  std::ostringstream cameras;
  cameras << "# Camera list with one line of data per camera:\n"
             "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
             "# Number of cameras: "
          << model.cameras.size() << "\n";
  for (const auto& [id, camera] : model.cameras) {
    cameras << camera.camera_id << " " << CameraModelName(camera.model) << " " << camera.width << " " << camera.height;
    for (double p : camera.params) cameras << " " << FormatDouble(p);
    cameras << "\n";
  }
  std::ostringstream images;
  images << "# Image list with two lines of data per image:\n"
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
            "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
            "# Number of images: "
         << model.images.size() << "\n";
  for (const auto& [id, image] : model.images) {
    images << image.image_id;
    for (int k = 0; k < 4; ++k) images << " " << FormatDouble(image.qvec[k]);
    for (int k = 0; k < 3; ++k) images << " " << FormatDouble(image.tvec[k]);
    images << " " << image.camera_id << " " << image.name << "\n";
    for (size_t p = 0; p < image.points2D.size(); ++p) {
      if (p > 0) images << " ";
      images << FormatDouble(image.points2D[p].x()) << " " << FormatDouble(image.points2D[p].y()) << " "
             << image.point3D_ids.at(p);
    }
    images << "\n";
  }
  std::ostringstream points;
  points << "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
            "# Number of points: "
         << model.points3D.size() << "\n";
  for (const auto& [id, point] : model.points3D) {
    points << point.point3D_id;
    for (int k = 0; k < 3; ++k) points << " " << FormatDouble(point.xyz[k]);
    for (int k = 0; k < 3; ++k) points << " " << static_cast<int>(point.rgb[k]);
    points << " " << FormatDouble(point.error);
    for (const auto& element : point.track) points << " " << element.image_id << " " << element.point2D_idx;
    points << "\n";
  }
  WriteFileAtomically((fs::path(dir) / "cameras.txt").string(), cameras.str());
  WriteFileAtomically((fs::path(dir) / "images.txt").string(), images.str());
  WriteFileAtomically((fs::path(dir) / "points3D.txt").string(), points.str());
}

}  // namespace mvs
