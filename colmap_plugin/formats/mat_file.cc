// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/mat_file.h"

#include "colmap_plugin/formats/workspace.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace mvs {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

// Parses one "<digits>&" field of the header starting at `*pos`.
long ParseHeaderField(const std::string& bytes, size_t* pos, const std::string& path, const char* what) {
  size_t end = *pos;
  while (end < bytes.size() && end - *pos < 10 && bytes[end] >= '0' && bytes[end] <= '9') ++end;
  if (end == *pos || end >= bytes.size() || bytes[end] != '&') {
    Fail(path, std::string("not a COLMAP matrix file (malformed ") + what + " in the W&H&C& header)");
  }
  const long value = std::stol(bytes.substr(*pos, end - *pos));
  *pos = end + 1;
  return value;
}

}  // namespace

MatFile::MatFile(int width, int height, int channels, float fill)
    : width_(width), height_(height), channels_(channels) {
  if (width <= 0 || height <= 0 || channels <= 0) {
    throw std::invalid_argument("MatFile: sizes must be positive, got " + std::to_string(width) + "x" +
                                std::to_string(height) + "x" + std::to_string(channels));
  }
  data_.assign(static_cast<size_t>(width) * height * channels, fill);
}

MatFile ReadMatFile(const std::string& path, int expected_channels) {
  if (std::filesystem::is_directory(path)) Fail(path, "is a folder, not a matrix file");
  std::ifstream file(path, std::ios::binary);
  if (!file) Fail(path, "cannot open matrix file");
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  return ParseMatFile(bytes, path, expected_channels);
}

MatFile ParseMatFile(const std::string& bytes, const std::string& path, int expected_channels) {
  size_t pos = 0;
  const long width = ParseHeaderField(bytes, &pos, path, "width");
  const long height = ParseHeaderField(bytes, &pos, path, "height");
  const long channels = ParseHeaderField(bytes, &pos, path, "channels");
  if (width <= 0 || height <= 0 || channels <= 0 || width > 100000 || height > 100000 || channels > 16) {
    Fail(path, "implausible matrix size " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                   std::to_string(channels));
  }
  if (expected_channels > 0 && channels != expected_channels) {
    Fail(path, "has " + std::to_string(channels) + " channels, expected " + std::to_string(expected_channels));
  }
  const size_t expected_bytes = static_cast<size_t>(width) * height * channels * sizeof(float);
  const size_t data_bytes = bytes.size() - pos;
  if (data_bytes < expected_bytes) {
    Fail(path, "truncated: header says " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                   std::to_string(channels) + " (" + std::to_string(expected_bytes) + " bytes of data) but only " +
                   std::to_string(data_bytes) + " bytes follow");
  }
  if (data_bytes > expected_bytes) {
    Fail(path, "oversized: " + std::to_string(data_bytes - expected_bytes) + " bytes more than the header's " +
                   std::to_string(width) + "x" + std::to_string(height) + "x" + std::to_string(channels) +
                   " floats (a newline after the header?)");
  }
  MatFile mat(static_cast<int>(width), static_cast<int>(height), static_cast<int>(channels));
  std::memcpy(mat.data().data(), bytes.data() + pos, expected_bytes);
  for (size_t i = 0; i < mat.data().size(); ++i) {
    if (!std::isfinite(mat.data()[i])) {
      const size_t plane = static_cast<size_t>(width) * height;
      Fail(path, "non-finite value at row " + std::to_string((i % plane) / width) + ", column " +
                     std::to_string(i % width) + ", channel " + std::to_string(i / plane));
    }
  }
  return mat;
}

void WriteMatFile(const std::string& path, const MatFile& mat) {
  if (mat.empty()) Fail(path, "refusing to write an empty matrix");
  for (float value : mat.data()) {
    if (!std::isfinite(value)) Fail(path, "refusing to write a non-finite value (write 0 for invalid pixels)");
  }
  std::string bytes =
      std::to_string(mat.width()) + "&" + std::to_string(mat.height()) + "&" + std::to_string(mat.channels()) + "&";
  const size_t header = bytes.size();
  bytes.resize(header + mat.data().size() * sizeof(float));
  std::memcpy(&bytes[header], mat.data().data(), mat.data().size() * sizeof(float));
  WriteFileAtomically(path, bytes);
}

}  // namespace mvs
