// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/sparse_model.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mvs {
namespace {

namespace fs = std::filesystem;

struct ModelInfo {
  CameraModel model;
  const char* name;
  int num_params;
};

constexpr ModelInfo kModels[] = {
    {CameraModel::kSimplePinhole, "SIMPLE_PINHOLE", 3},
    {CameraModel::kPinhole, "PINHOLE", 4},
    {CameraModel::kSimpleRadial, "SIMPLE_RADIAL", 4},
    {CameraModel::kRadial, "RADIAL", 5},
    {CameraModel::kOpenCV, "OPENCV", 8},
    {CameraModel::kOpenCVFisheye, "OPENCV_FISHEYE", 8},
    {CameraModel::kFullOpenCV, "FULL_OPENCV", 12},
    {CameraModel::kFOV, "FOV", 5},
    {CameraModel::kSimpleRadialFisheye, "SIMPLE_RADIAL_FISHEYE", 4},
    {CameraModel::kRadialFisheye, "RADIAL_FISHEYE", 5},
    {CameraModel::kThinPrismFisheye, "THIN_PRISM_FISHEYE", 12},
};

const ModelInfo& Info(CameraModel model) {
  for (const auto& info : kModels) {
    if (info.model == model) return info;
  }
  throw std::runtime_error("unknown camera model id " + std::to_string(static_cast<int>(model)));
}

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

std::string ReadBinaryFile(const std::string& path) {
  if (std::filesystem::is_directory(path)) Fail(path, "is a folder, not a file");
  std::ifstream file(path, std::ios::binary);
  if (!file) Fail(path, "cannot open file");
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

// Sequential little-endian reader over a whole file in memory, failing with the file name and offset.
class BinaryReader {
 public:
  BinaryReader(const std::string& bytes, const std::string& path) : path_(path), bytes_(bytes) {}

  template <typename T>
  T Read() {
    Need(sizeof(T));
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }

  std::string ReadNullTerminated() {
    const size_t end = bytes_.find('\0', offset_);
    if (end == std::string::npos)
      Fail(path_, "truncated file (unterminated image name at byte " + std::to_string(offset_) + ")");
    std::string value = bytes_.substr(offset_, end - offset_);
    offset_ = end + 1;
    return value;
  }

  // Guards against a corrupt count making us allocate terabytes: each element needs >= min_bytes.
  uint64_t ReadCount(size_t min_bytes_each, const char* what) {
    const uint64_t count = Read<uint64_t>();
    if (min_bytes_each > 0 && count > Remaining() / min_bytes_each) {
      Fail(path_, "truncated or corrupt file: " + std::string(what) + " count " + std::to_string(count) +
                      " does not fit in the remaining " + std::to_string(Remaining()) + " bytes");
    }
    return count;
  }

  void ExpectEnd() const {
    if (offset_ != bytes_.size()) {
      Fail(path_,
           "corrupt file: " + std::to_string(bytes_.size() - offset_) + " unexpected bytes after the last record");
    }
  }

  size_t Remaining() const { return bytes_.size() - offset_; }
  const std::string& path() const { return path_; }

 private:
  void Need(size_t n) const {
    if (offset_ + n > bytes_.size()) {
      Fail(path_, "truncated file (needed " + std::to_string(n) + " bytes at byte " + std::to_string(offset_) + " of " +
                      std::to_string(bytes_.size()) + ")");
    }
  }

  const std::string& path_;
  const std::string& bytes_;
  size_t offset_ = 0;
};

void CheckFinite(double value, const std::string& path, const std::string& what) {
  if (!std::isfinite(value)) Fail(path, "non-finite " + what);
}

Camera ValidatedCamera(Camera camera, const std::string& path) {
  const int expected = CameraModelNumParams(camera.model);
  if (static_cast<int>(camera.params.size()) != expected) {
    Fail(path, "camera " + std::to_string(camera.camera_id) + " (" + CameraModelName(camera.model) + ") has " +
                   std::to_string(camera.params.size()) + " parameters, expected " + std::to_string(expected));
  }
  if (camera.width == 0 || camera.height == 0 || camera.width > 1000000 || camera.height > 1000000) {
    Fail(path, "camera " + std::to_string(camera.camera_id) + " has an invalid size " + std::to_string(camera.width) +
                   "x" + std::to_string(camera.height));
  }
  for (double p : camera.params) CheckFinite(p, path, "camera parameter");
  return camera;
}

}  // namespace

// --- binary -------------------------------------------------------------------------------------------

std::map<uint32_t, Camera> ParseCamerasBinary(const std::string& bytes, const std::string& path) {
  BinaryReader reader(bytes, path);
  std::map<uint32_t, Camera> cameras;
  const uint64_t count = reader.ReadCount(4 + 4 + 8 + 8, "camera");
  for (uint64_t i = 0; i < count; ++i) {
    Camera camera;
    camera.camera_id = reader.Read<uint32_t>();
    const int model_id = reader.Read<int32_t>();
    try {
      camera.model = CameraModelFromId(model_id);
    } catch (const std::exception&) {
      Fail(path, "camera " + std::to_string(camera.camera_id) + " has unknown model id " + std::to_string(model_id));
    }
    camera.width = reader.Read<uint64_t>();
    camera.height = reader.Read<uint64_t>();
    camera.params.resize(CameraModelNumParams(camera.model));
    for (double& p : camera.params) p = reader.Read<double>();
    if (!cameras.emplace(camera.camera_id, ValidatedCamera(camera, path)).second) {
      Fail(path, "duplicate camera id " + std::to_string(camera.camera_id));
    }
  }
  reader.ExpectEnd();
  return cameras;
}

std::map<uint32_t, Image> ParseImagesBinary(const std::string& bytes, const std::string& path) {
  BinaryReader reader(bytes, path);
  std::map<uint32_t, Image> images;
  const uint64_t count = reader.ReadCount(4 + 7 * 8 + 4 + 1 + 8, "image");
  for (uint64_t i = 0; i < count; ++i) {
    Image image;
    image.image_id = reader.Read<uint32_t>();
    for (int k = 0; k < 4; ++k) image.qvec[k] = reader.Read<double>();
    for (int k = 0; k < 3; ++k) image.tvec[k] = reader.Read<double>();
    image.camera_id = reader.Read<uint32_t>();
    image.name = reader.ReadNullTerminated();
    const uint64_t num_points = reader.ReadCount(24, "point2D");
    image.points2D.resize(num_points);
    image.point3D_ids.resize(num_points);
    for (uint64_t p = 0; p < num_points; ++p) {
      image.points2D[p].x() = reader.Read<double>();
      image.points2D[p].y() = reader.Read<double>();
      const uint64_t id = reader.Read<uint64_t>();
      image.point3D_ids[p] = id == std::numeric_limits<uint64_t>::max() ? kInvalidPoint3DId : static_cast<int64_t>(id);
    }
    for (int k = 0; k < 4; ++k) CheckFinite(image.qvec[k], path, "quaternion of image " + image.name);
    for (int k = 0; k < 3; ++k) CheckFinite(image.tvec[k], path, "translation of image " + image.name);
    if (!images.emplace(image.image_id, std::move(image)).second) {
      Fail(path, "duplicate image id " + std::to_string(image.image_id));
    }
  }
  reader.ExpectEnd();
  return images;
}

std::map<uint64_t, Point3D> ParsePoints3DBinary(const std::string& bytes, const std::string& path) {
  BinaryReader reader(bytes, path);
  std::map<uint64_t, Point3D> points;
  const uint64_t count = reader.ReadCount(8 + 24 + 3 + 8 + 8, "point3D");
  for (uint64_t i = 0; i < count; ++i) {
    Point3D point;
    point.point3D_id = reader.Read<uint64_t>();
    for (int k = 0; k < 3; ++k) point.xyz[k] = reader.Read<double>();
    for (int k = 0; k < 3; ++k) point.rgb[k] = reader.Read<uint8_t>();
    point.error = reader.Read<double>();
    const uint64_t track_length = reader.ReadCount(8, "track element");
    point.track.resize(track_length);
    for (auto& element : point.track) {
      element.image_id = reader.Read<uint32_t>();
      element.point2D_idx = reader.Read<uint32_t>();
    }
    for (int k = 0; k < 3; ++k)
      CheckFinite(point.xyz[k], path, "coordinate of point " + std::to_string(point.point3D_id));
    if (!points.emplace(point.point3D_id, std::move(point)).second) {
      Fail(path, "duplicate point3D id " + std::to_string(point.point3D_id));
    }
  }
  reader.ExpectEnd();
  return points;
}

namespace {

// --- text ---------------------------------------------------------------------------------------------

// Yields the non-comment, non-empty lines of a text model file (its whole text in memory) with their line numbers.
class TextLines {
 public:
  TextLines(const std::string& text, const std::string& path) : path_(path), file_(text) {}
  // `keep_empty` returns empty lines too (the POINTS2D line of an image may be empty).
  bool Next(std::string* line, bool keep_empty = false) {
    while (std::getline(file_, *line)) {
      ++line_number_;
      if (!line->empty() && line->back() == '\r') line->pop_back();
      if (keep_empty) return true;
      const size_t first = line->find_first_not_of(" \t");
      if (first == std::string::npos || (*line)[first] == '#') continue;
      return true;
    }
    return false;
  }
  [[noreturn]] void FailLine(const std::string& what) const {
    Fail(path_, "line " + std::to_string(line_number_) + ": " + what);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::istringstream file_;
  int line_number_ = 0;
};

template <typename T>
T ParseField(std::istringstream& stream, const TextLines& lines, const char* what) {
  T value;
  if (!(stream >> value)) lines.FailLine(std::string("malformed or missing ") + what);
  return value;
}

void ExpectNoTrailing(std::istringstream& stream, const TextLines& lines) {
  std::string rest;
  if (stream >> rest) lines.FailLine("unexpected trailing field '" + rest + "'");
}

}  // namespace

std::map<uint32_t, Camera> ParseCamerasText(const std::string& text, const std::string& path) {
  TextLines lines(text, path);
  std::map<uint32_t, Camera> cameras;
  std::string line;
  while (lines.Next(&line)) {
    std::istringstream stream(line);
    Camera camera;
    camera.camera_id = ParseField<uint32_t>(stream, lines, "CAMERA_ID");
    const std::string model = ParseField<std::string>(stream, lines, "MODEL");
    try {
      camera.model = CameraModelFromName(model);
    } catch (const std::exception&) {
      lines.FailLine("unknown camera model '" + model + "'");
    }
    camera.width = ParseField<uint64_t>(stream, lines, "WIDTH");
    camera.height = ParseField<uint64_t>(stream, lines, "HEIGHT");
    camera.params.resize(CameraModelNumParams(camera.model));
    for (double& p : camera.params) p = ParseField<double>(stream, lines, "camera parameter");
    ExpectNoTrailing(stream, lines);
    if (!cameras.emplace(camera.camera_id, ValidatedCamera(camera, path)).second) {
      lines.FailLine("duplicate camera id " + std::to_string(camera.camera_id));
    }
  }
  return cameras;
}

std::map<uint32_t, Image> ParseImagesText(const std::string& text, const std::string& path) {
  TextLines lines(text, path);
  std::map<uint32_t, Image> images;
  std::string line;
  while (lines.Next(&line)) {
    std::istringstream stream(line);
    Image image;
    image.image_id = ParseField<uint32_t>(stream, lines, "IMAGE_ID");
    for (int k = 0; k < 4; ++k) image.qvec[k] = ParseField<double>(stream, lines, "quaternion");
    for (int k = 0; k < 3; ++k) image.tvec[k] = ParseField<double>(stream, lines, "translation");
    image.camera_id = ParseField<uint32_t>(stream, lines, "CAMERA_ID");
    std::getline(stream >> std::ws, image.name);
    while (!image.name.empty() && (image.name.back() == ' ' || image.name.back() == '\t')) image.name.pop_back();
    if (image.name.empty()) lines.FailLine("missing image NAME");
    for (int k = 0; k < 4; ++k) CheckFinite(image.qvec[k], path, "quaternion of image " + image.name);
    for (int k = 0; k < 3; ++k) CheckFinite(image.tvec[k], path, "translation of image " + image.name);
    // The next line holds POINTS2D as (X, Y, POINT3D_ID) triples, possibly empty.
    if (!lines.Next(&line, /*keep_empty=*/true)) lines.FailLine("missing POINTS2D line of image " + image.name);
    std::istringstream points(line);
    double x, y;
    int64_t id;
    while (points >> x) {
      if (!(points >> y >> id)) lines.FailLine("malformed POINTS2D triple of image " + image.name);
      image.points2D.emplace_back(x, y);
      image.point3D_ids.push_back(id < 0 ? kInvalidPoint3DId : id);
    }
    if (!points.eof()) lines.FailLine("malformed POINTS2D line of image " + image.name);
    const uint32_t image_id = image.image_id;
    if (!images.emplace(image_id, std::move(image)).second) {
      lines.FailLine("duplicate image id " + std::to_string(image_id));
    }
  }
  return images;
}

std::map<uint64_t, Point3D> ParsePoints3DText(const std::string& text, const std::string& path) {
  TextLines lines(text, path);
  std::map<uint64_t, Point3D> points;
  std::string line;
  while (lines.Next(&line)) {
    std::istringstream stream(line);
    Point3D point;
    point.point3D_id = ParseField<uint64_t>(stream, lines, "POINT3D_ID");
    for (int k = 0; k < 3; ++k) point.xyz[k] = ParseField<double>(stream, lines, "coordinate");
    for (int k = 0; k < 3; ++k) {
      const int c = ParseField<int>(stream, lines, "colour");
      if (c < 0 || c > 255) lines.FailLine("colour out of range");
      point.rgb[k] = static_cast<uint8_t>(c);
    }
    point.error = ParseField<double>(stream, lines, "ERROR");
    uint32_t image_id;
    while (stream >> image_id) {
      TrackElement element;
      element.image_id = image_id;
      element.point2D_idx = ParseField<uint32_t>(stream, lines, "POINT2D_IDX");
      point.track.push_back(element);
    }
    if (!stream.eof()) lines.FailLine("malformed TRACK");
    for (int k = 0; k < 3; ++k)
      CheckFinite(point.xyz[k], path, "coordinate of point " + std::to_string(point.point3D_id));
    const uint64_t point_id = point.point3D_id;
    if (!points.emplace(point_id, std::move(point)).second) {
      lines.FailLine("duplicate point3D id " + std::to_string(point_id));
    }
  }
  return points;
}

namespace {

void RequireFolder(const std::string& dir) {
  if (!fs::is_directory(dir)) {
    throw std::runtime_error(dir + ": sparse model folder does not exist");
  }
}

}  // namespace

std::string CameraModelName(CameraModel model) { return Info(model).name; }

CameraModel CameraModelFromName(const std::string& name) {
  for (const auto& info : kModels) {
    if (name == info.name) return info.model;
  }
  throw std::runtime_error("unknown camera model '" + name + "'");
}

CameraModel CameraModelFromId(int id) { return Info(static_cast<CameraModel>(id)).model; }

int CameraModelNumParams(CameraModel model) { return Info(model).num_params; }

Camera Camera::Pinhole(uint32_t camera_id, uint64_t width, uint64_t height, double fx, double fy, double cx,
                       double cy) {
  Camera camera;
  camera.camera_id = camera_id;
  camera.model = CameraModel::kPinhole;
  camera.width = width;
  camera.height = height;
  camera.params = {fx, fy, cx, cy};
  return camera;
}

bool Camera::IsPinhole() const { return model == CameraModel::kPinhole || model == CameraModel::kSimplePinhole; }

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  if (model == CameraModel::kSimplePinhole) {
    K(0, 0) = K(1, 1) = params.at(0);
    K(0, 2) = params.at(1);
    K(1, 2) = params.at(2);
  } else if (model == CameraModel::kPinhole) {
    K(0, 0) = params.at(0);
    K(1, 1) = params.at(1);
    K(0, 2) = params.at(2);
    K(1, 2) = params.at(3);
  } else {
    throw std::runtime_error("camera " + std::to_string(camera_id) + " uses the " + CameraModelName(model) +
                             " model; dense stereo needs undistorted PINHOLE or SIMPLE_PINHOLE cameras: "
                             "run `colmap image_undistorter` first");
  }
  return K;
}

Eigen::Matrix3d Image::R() const {
  return Eigen::Quaterniond(qvec[0], qvec[1], qvec[2], qvec[3]).normalized().toRotationMatrix();
}

Eigen::Vector3d Image::ProjectionCenter() const { return -R().transpose() * tvec; }

void Image::SetPose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;  // COLMAP writes qw >= 0
  qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  tvec = translation;
}

void SparseModel::CheckConsistency(const std::string& source) const {
  for (const auto& [id, image] : images) {
    if (!cameras.count(image.camera_id)) {
      throw std::runtime_error(source + ": image " + image.name + " refers to missing camera " +
                               std::to_string(image.camera_id));
    }
    for (int64_t point_id : image.point3D_ids) {
      if (point_id != kInvalidPoint3DId && !points3D.count(static_cast<uint64_t>(point_id))) {
        throw std::runtime_error(source + ": image " + image.name + " refers to missing point3D " +
                                 std::to_string(point_id));
      }
    }
  }
  for (const auto& [id, point] : points3D) {
    for (const auto& element : point.track) {
      const auto image = images.find(element.image_id);
      if (image == images.end()) {
        throw std::runtime_error(source + ": point3D " + std::to_string(id) + " refers to missing image " +
                                 std::to_string(element.image_id));
      }
      if (element.point2D_idx >= image->second.points2D.size()) {
        throw std::runtime_error(source + ": point3D " + std::to_string(id) + " refers to point2D " +
                                 std::to_string(element.point2D_idx) + " of image " + image->second.name +
                                 ", which has only " + std::to_string(image->second.points2D.size()));
      }
    }
  }
}

SparseModel ReadSparseModelBinary(const std::string& dir) {
  RequireFolder(dir);
  SparseModel model;
  const std::string cameras = (fs::path(dir) / "cameras.bin").string();
  const std::string images = (fs::path(dir) / "images.bin").string();
  const std::string points3D = (fs::path(dir) / "points3D.bin").string();
  model.cameras = ParseCamerasBinary(ReadBinaryFile(cameras), cameras);
  model.images = ParseImagesBinary(ReadBinaryFile(images), images);
  model.points3D = ParsePoints3DBinary(ReadBinaryFile(points3D), points3D);
  model.CheckConsistency(dir);
  return model;
}

SparseModel ReadSparseModelText(const std::string& dir) {
  RequireFolder(dir);
  SparseModel model;
  const std::string cameras = (fs::path(dir) / "cameras.txt").string();
  const std::string images = (fs::path(dir) / "images.txt").string();
  const std::string points = (fs::path(dir) / "points3D.txt").string();
  model.cameras = ParseCamerasText(ReadBinaryFile(cameras), cameras);
  model.images = ParseImagesText(ReadBinaryFile(images), images);
  model.points3D = ParsePoints3DText(ReadBinaryFile(points), points);
  model.CheckConsistency(dir);
  return model;
}

SparseModel ReadSparseModel(const std::string& dir) {
  RequireFolder(dir);
  const fs::path root(dir);
  // COLMAP prefers the binary files when both exist.
  if (fs::exists(root / "cameras.bin") || fs::exists(root / "images.bin") || fs::exists(root / "points3D.bin")) {
    return ReadSparseModelBinary(dir);
  }
  if (fs::exists(root / "cameras.txt") || fs::exists(root / "images.txt") || fs::exists(root / "points3D.txt")) {
    return ReadSparseModelText(dir);
  }
  throw std::runtime_error(dir + ": no sparse model (neither cameras.bin nor cameras.txt)");
}

}  // namespace mvs
