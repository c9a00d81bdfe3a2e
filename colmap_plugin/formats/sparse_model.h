// SPDX-License-Identifier: BSD-3-Clause
// COLMAP sparse models (cameras, images, points3D) in the binary and the text format.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace mvs {

// COLMAP camera model ids, in COLMAP's numbering (cameras.bin stores the id).
enum class CameraModel : int {
  kSimplePinhole = 0,
  kPinhole = 1,
  kSimpleRadial = 2,
  kRadial = 3,
  kOpenCV = 4,
  kOpenCVFisheye = 5,
  kFullOpenCV = 6,
  kFOV = 7,
  kSimpleRadialFisheye = 8,
  kRadialFisheye = 9,
  kThinPrismFisheye = 10,
};

// "PINHOLE" <-> kPinhole; throws std::runtime_error for unknown names / ids.
std::string CameraModelName(CameraModel model);
CameraModel CameraModelFromName(const std::string& name);
CameraModel CameraModelFromId(int id);
int CameraModelNumParams(CameraModel model);

struct Camera {
  uint32_t camera_id = 0;
  CameraModel model = CameraModel::kPinhole;
  uint64_t width = 0;
  uint64_t height = 0;
  std::vector<double> params;  // COLMAP order, e.g. PINHOLE: fx fy cx cy.

  // A PINHOLE camera (fx fy cx cy), the model of every undistorted dense workspace.
  static Camera Pinhole(uint32_t camera_id, uint64_t width, uint64_t height, double fx, double fy, double cx,
                        double cy);

  bool IsPinhole() const;
  // Intrinsic matrix of a PINHOLE / SIMPLE_PINHOLE camera; throws for others.
  Eigen::Matrix3d K() const;
};

constexpr int64_t kInvalidPoint3DId = -1;

struct Image {
  uint32_t image_id = 0;
  Eigen::Vector4d qvec{1, 0, 0, 0};  // world-to-camera rotation, (w, x, y, z).
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();
  uint32_t camera_id = 0;
  std::string name;
  std::vector<Eigen::Vector2d> points2D;
  std::vector<int64_t> point3D_ids;  // kInvalidPoint3DId where a 2D point has none.

  Eigen::Matrix3d R() const;                 // X_cam = R X_world + t
  Eigen::Vector3d ProjectionCenter() const;  // C = -R^T t
  void SetPose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t);
};

struct TrackElement {
  uint32_t image_id = 0;
  uint32_t point2D_idx = 0;
};

struct Point3D {
  uint64_t point3D_id = 0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<uint8_t, 3> rgb{0, 0, 0};
  double error = 0;
  std::vector<TrackElement> track;
};

struct SparseModel {
  std::map<uint32_t, Camera> cameras;
  std::map<uint32_t, Image> images;
  std::map<uint64_t, Point3D> points3D;

  // Checks references (image -> camera, track -> image / point2D) and throws naming the first broken one.
  void CheckConsistency(const std::string& source) const;
};

// Reads `dir`/{cameras,images,points3D}.bin, else the .txt files. Errors name the file and the problem
// (missing folder, truncated file, malformed line, unknown camera model, ...).
SparseModel ReadSparseModel(const std::string& dir);
SparseModel ReadSparseModelBinary(const std::string& dir);
SparseModel ReadSparseModelText(const std::string& dir);

// One binary file from its bytes (what ReadSparseModelBinary reads from cameras.bin, images.bin, points3D.bin);
// `source` names the file in errors. References between the files are not checked (CheckConsistency).
std::map<uint32_t, Camera> ParseCamerasBinary(const std::string& bytes, const std::string& source);
std::map<uint32_t, Image> ParseImagesBinary(const std::string& bytes, const std::string& source);
std::map<uint64_t, Point3D> ParsePoints3DBinary(const std::string& bytes, const std::string& source);
// The same for the text files (cameras.txt, images.txt, points3D.txt), from their whole text.
std::map<uint32_t, Camera> ParseCamerasText(const std::string& text, const std::string& source);
std::map<uint32_t, Image> ParseImagesText(const std::string& text, const std::string& source);
std::map<uint64_t, Point3D> ParsePoints3DText(const std::string& text, const std::string& source);

// Writers create `dir` if needed; each file is written to a temporary name and renamed.
void WriteSparseModelBinary(const SparseModel& model, const std::string& dir);
void WriteSparseModelText(const SparseModel& model, const std::string& dir);

}  // namespace mvs
