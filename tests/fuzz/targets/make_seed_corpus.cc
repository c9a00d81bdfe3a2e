// SPDX-License-Identifier: BSD-3-Clause
// Writes the seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/) with the project's own writers:
// small valid files, and a few invalid ones next to what the readers must reject. Run by
// `bash tests/fuzz/run_fuzzers.sh --make-seeds`; the files it writes are committed (crash inputs found later are
// added beside them by hand, under crash-* names).
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/ply.h"
#include "colmap_plugin/formats/sparse_model.h"
#include "pointmvsnet/weights_file_format.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace mvs {
namespace {

std::string ReadBytes(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

class Corpus {
 public:
  explicit Corpus(const fs::path& root) : root_(root) {}
  void Add(const std::string& target, const std::string& name, const std::string& bytes) {
    fs::create_directories(root_ / target);
    std::ofstream file(root_ / target / name, std::ios::binary | std::ios::trunc);
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!file) throw std::runtime_error("cannot write " + (root_ / target / name).string());
  }
  fs::path Scratch(const std::string& name) const { return root_ / (".scratch-" + name); }

 private:
  fs::path root_;
};

template <typename T>
std::string Raw(const std::vector<T>& values) {
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

void MatSeeds(Corpus& corpus) {
  const fs::path scratch = corpus.Scratch("mat.bin");
  MatFile depth(4, 3, 1);
  for (size_t i = 0; i < depth.data().size(); ++i) depth.data()[i] = 1.5f + 0.25f * i;
  WriteMatFile(scratch.string(), depth);
  const std::string good = ReadBytes(scratch);
  corpus.Add("mat_file", "valid-depth-4x3x1.bin", good);
  MatFile normal(3, 2, 3, 0.0f);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) normal.at(r, c, 2) = -1.0f;
  WriteMatFile(scratch.string(), normal);
  corpus.Add("mat_file", "valid-normal-3x2x3.bin", ReadBytes(scratch));
  fs::remove(scratch);
  corpus.Add("mat_file", "invalid-newline-after-header.bin", "4&3&1&\n" + good.substr(6));
  corpus.Add("mat_file", "invalid-truncated.bin", good.substr(0, good.size() - 3));
  corpus.Add("mat_file", "invalid-nan.bin",
             "1&1&1&" + Raw(std::vector<float>{std::numeric_limits<float>::quiet_NaN()}));
  corpus.Add("mat_file", "invalid-huge-header.bin", "100000&100000&16&");
  corpus.Add("mat_file", "invalid-zero-width.bin", "0&5&1&");
}

SparseModel SmallModel() {
  SparseModel model;
  model.cameras[1] = Camera::Pinhole(1, 64, 48, 50, 52, 32, 24);
  Camera radial;
  radial.camera_id = 2;
  radial.model = CameraModel::kSimpleRadial;
  radial.width = 32;
  radial.height = 32;
  radial.params = {40, 16, 16, 0.01};
  model.cameras[2] = radial;
  for (uint32_t id = 1; id <= 2; ++id) {
    Image image;
    image.image_id = id;
    image.camera_id = id;
    image.name = "view" + std::to_string(id) + ".png";
    image.tvec = Eigen::Vector3d(0.1 * id, 0, 1);
    image.points2D = {{10, 12}, {20.5, 7.25}, {3, 4}};
    image.point3D_ids = {7, 8, kInvalidPoint3DId};
    model.images[id] = image;
  }
  for (uint64_t id : {7, 8}) {
    Point3D point;
    point.point3D_id = id;
    point.xyz = Eigen::Vector3d(0.5, -0.25, 3.0 + id);
    point.rgb = {200, 100, static_cast<uint8_t>(id)};
    point.error = 0.75;
    point.track = {{1, static_cast<uint32_t>(id - 7)}, {2, static_cast<uint32_t>(id - 7)}};
    model.points3D[id] = point;
  }
  return model;
}

void SparseSeeds(Corpus& corpus) {
  const fs::path scratch = corpus.Scratch("sparse");
  WriteSparseModelBinary(SmallModel(), scratch.string());
  for (const auto& [file, target] : {std::pair<std::string, std::string>{"cameras.bin", "cameras_bin"},
                                     {"images.bin", "images_bin"},
                                     {"points3D.bin", "points3D_bin"}}) {
    const std::string good = ReadBytes(scratch / file);
    corpus.Add(target, "valid-" + file, good);
    corpus.Add(target, "invalid-truncated.bin", good.substr(0, good.size() - 5));
    corpus.Add(target, "invalid-trailing-bytes.bin", good + "junk");
    std::string huge_count = good;
    huge_count[7] = '\x7f';
    corpus.Add(target, "invalid-huge-count.bin", huge_count);
    corpus.Add(target, "valid-empty.bin", std::string(8, '\0'));
  }
  std::string cameras = ReadBytes(scratch / "cameras.bin");
  cameras[8 + 4] = 99;
  corpus.Add("cameras_bin", "invalid-model-id.bin", cameras);
  fs::remove_all(scratch);

  // The text files, as WriteSparseModelText writes them, and as people edit them by hand.
  WriteSparseModelText(SmallModel(), scratch.string());
  for (const auto& [file, target] : {std::pair<std::string, std::string>{"cameras.txt", "cameras_txt"},
                                     {"images.txt", "images_txt"},
                                     {"points3D.txt", "points3D_txt"}}) {
    const std::string good = ReadBytes(scratch / file);
    corpus.Add(target, "valid-" + file, good);
    corpus.Add(target, "valid-comments-only.txt", "# a header\n\n   # indented comment\n");
    std::string crlf;
    for (char c : good) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    corpus.Add(target, "valid-crlf.txt", crlf);
    corpus.Add(target, "invalid-truncated.txt", good.substr(0, good.size() - 4) + "x\n");
    corpus.Add(target, "invalid-duplicated.txt", good + good);  // every id twice
  }
  corpus.Add("cameras_txt", "invalid-unknown-model.txt", "1 FISHEYE_MAGIC 64 48 50 32 24\n");
  corpus.Add("cameras_txt", "invalid-duplicate-id.txt", "1 PINHOLE 64 48 50 52 32 24\n1 PINHOLE 64 48 50 52 32 24\n");
  corpus.Add("cameras_txt", "invalid-nan-parameter.txt", "1 SIMPLE_PINHOLE 64 48 nan 32 24\n");
  corpus.Add("images_txt", "valid-empty-points2D-and-spaced-name.txt", "3 1 0 0 0 0 0 1 1 my view 3.png\n\n");
  corpus.Add("images_txt", "invalid-missing-points2D-line.txt", "3 1 0 0 0 0 0 1 1 view3.png\n");
  corpus.Add("images_txt", "invalid-broken-triple.txt", "3 1 0 0 0 0 0 1 1 view3.png\n10 12 7 20.5\n");
  corpus.Add("points3D_txt", "invalid-colour-out-of-range.txt", "7 0.5 -0.25 10 300 100 7 0.75 1 0\n");
  corpus.Add("points3D_txt", "invalid-broken-track.txt", "7 0.5 -0.25 10 200 100 7 0.75 1 0 2\n");
  fs::remove_all(scratch);
}

void PlySeeds(Corpus& corpus) {
  const fs::path scratch = corpus.Scratch("cloud.ply");
  PlyData cloud;
  cloud.vertices = {{1, 2, 3}, {-4.5f, 0.25f, 1e-3f}, {0, 0, 7}};
  cloud.normals = {{0, 0, -1}, {0.6f, 0.8f, 0}, {1, 0, 0}};
  cloud.colors = {{{255, 0, 7}}, {{1, 2, 3}}, {{9, 9, 9}}};
  WritePly(scratch.string(), cloud);
  const std::string fused = ReadBytes(scratch);
  corpus.Add("ply", "valid-fused.ply", fused);
  PlyData mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  mesh.faces = {{0, 1, 2}, {2, 1, 3}};
  WritePly(scratch.string(), mesh);
  const std::string binary_mesh = ReadBytes(scratch);
  corpus.Add("ply", "valid-mesh.ply", binary_mesh);
  fs::remove(scratch);
  corpus.Add("ply", "valid-ascii-quad.ply",
             "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nelement vertex 4\r\nproperty double x\r\n"
             "property double y\r\nproperty double z\r\nproperty float s\r\nelement face 1\r\n"
             "property list uchar uint vertex_indices\r\nproperty uchar flags\r\nend_header\r\n"
             "0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n4 0 1 2 3 7\n");
  corpus.Add("ply", "valid-ascii-float-colors.ply",
             "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
             "property float diffuse_red\nproperty float diffuse_green\nproperty float diffuse_blue\n"
             "element camera 1\nproperty float view_px\nend_header\n1 2 3 0.5 1 0\n4\n");
  // Big-endian doubles, int16 and a list of shorts: every branch of the value decoder.
  std::string big =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nproperty short id\nelement face 1\nproperty list ushort short vertex_index\n"
      "end_header\n";
  const auto put_big = [&big](const void* value, size_t size) {
    for (size_t i = size; i-- > 0;) big.push_back(static_cast<const char*>(value)[i]);
  };
  for (int v = 0; v < 3; ++v) {
    for (int k = 0; k < 3; ++k) {
      const double coordinate = v == k ? 1.0 : 0.0;
      put_big(&coordinate, 8);
    }
    const int16_t id = static_cast<int16_t>(-v);
    put_big(&id, 2);
  }
  const uint16_t count = 3;
  put_big(&count, 2);
  for (int16_t index : {0, 1, 2}) put_big(&index, 2);
  corpus.Add("ply", "valid-big-endian.ply", big);
  corpus.Add("ply", "invalid-no-end-header.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
  corpus.Add("ply", "invalid-truncated.ply", fused.substr(0, fused.size() - 10));
  corpus.Add("ply", "invalid-face-index.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
             "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n");
  corpus.Add("ply", "invalid-huge-vertex-count.ply",
             "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
             "property float z\nend_header\n");
}

std::string Tensor(const std::string& name, WeightsDtype dtype, const std::vector<int64_t>& shape) {
  size_t elements = 1;
  for (int64_t d : shape) elements *= static_cast<size_t>(d);
  std::string data;
  if (dtype == WeightsDtype::kFloat32) {
    std::vector<float> values(elements);
    for (size_t i = 0; i < elements; ++i) values[i] = 0.5f * i - 1.0f;
    data = Raw(values);
  } else {
    std::vector<int64_t> values(elements);
    for (size_t i = 0; i < elements; ++i) values[i] = static_cast<int64_t>(i) * 3;
    data = Raw(values);
  }
  return WeightsTensorHeader(name, dtype, shape) + data;
}

void WeightsSeeds(Corpus& corpus) {
  NetworkConfig config;
  const std::string tensors = Tensor("model/conv.weight", WeightsDtype::kFloat32, {2, 1, 3, 3}) +
                              Tensor("model/bn.running_mean", WeightsDtype::kFloat32, {2}) +
                              Tensor("model/bn.num_batches_tracked", WeightsDtype::kInt64, {}) +
                              Tensor("model/empty", WeightsDtype::kFloat32, {0, 4});
  const std::string weights = WeightsFileHeader("weights", config, {}, 4) + tensors;
  corpus.Add("weights_file", "valid-weights.weights", weights);
  NetworkConfig training = TrainingNetworkConfig();
  training.depth_spacing = DepthSpacing::kInverse;
  training.drop_worst_sources = 1;
  corpus.Add(
      "weights_file", "valid-checkpoint.weights",
      WeightsFileHeader("checkpoint", training, {{"epoch", "3"}, {"step", "1200"}, {"learning_rate", "0.001"}}, 2) +
          Tensor("model/conv.weight", WeightsDtype::kFloat32, {2, 1, 3, 3}) +
          Tensor("optimizer/model/conv.weight/exp_avg", WeightsDtype::kFloat32, {2, 1, 3, 3}));
  corpus.Add("weights_file", "invalid-truncated.weights", weights.substr(0, weights.size() - 9));
  std::string newer = weights;
  newer.replace(newer.find("version=1"), 9, "version=2");
  corpus.Add("weights_file", "invalid-newer-version.weights", newer);
  corpus.Add("weights_file", "invalid-bad-config.weights",
             "PMVSNET-WEIGHTS\nversion=1\nkind=weights\n[config]\nnum_depth_planes=20\n[metadata]\ntensors=0\n");
  corpus.Add(
      "weights_file", "invalid-huge-shape.weights",
      WeightsFileHeader("weights", config, {}, 1) + "model/x float32 3 100000 100000 100000\n" + std::string(16, '\0'));
}

// Each seed does what its name says: valid-* parse, invalid-* throw.
int CheckSeeds(const fs::path& root) {
  const std::map<std::string, std::function<void(const std::string&)>> parsers = {
      {"mat_file", [](const std::string& bytes) { ParseMatFile(bytes, "seed"); }},
      {"cameras_bin", [](const std::string& bytes) { ParseCamerasBinary(bytes, "seed"); }},
      {"images_bin", [](const std::string& bytes) { ParseImagesBinary(bytes, "seed"); }},
      {"points3D_bin", [](const std::string& bytes) { ParsePoints3DBinary(bytes, "seed"); }},
      {"cameras_txt", [](const std::string& text) { ParseCamerasText(text, "seed"); }},
      {"images_txt", [](const std::string& text) { ParseImagesText(text, "seed"); }},
      {"points3D_txt", [](const std::string& text) { ParsePoints3DText(text, "seed"); }},
      {"ply", [](const std::string& bytes) { ParsePly(bytes, "seed"); }},
      {"weights_file", [](const std::string& bytes) { ParseWeightsFile(bytes, "seed"); }},
  };
  int failures = 0;
  for (const auto& [target, parse] : parsers) {
    for (const auto& entry : fs::directory_iterator(root / target)) {
      const std::string name = entry.path().filename().string();
      std::string error;
      try {
        parse(ReadBytes(entry.path()));
      } catch (const std::exception& e) {
        error = e.what();
      }
      const bool valid = name.rfind("valid-", 0) == 0, invalid = name.rfind("invalid-", 0) == 0;
      if ((valid && !error.empty()) || (invalid && error.empty())) {
        std::cerr << target << "/" << name << ": " << (error.empty() ? "parses" : error) << "\n";
        ++failures;
      }
    }
  }
  return failures;
}

}  // namespace
}  // namespace mvs

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " CORPUS_DIR   (writes CORPUS_DIR/<target>/*)\n";
    return 2;
  }
  mvs::Corpus corpus(argv[1]);
  mvs::MatSeeds(corpus);
  mvs::SparseSeeds(corpus);
  mvs::PlySeeds(corpus);
  mvs::WeightsSeeds(corpus);
  return mvs::CheckSeeds(argv[1]) == 0 ? 0 : 1;
}
