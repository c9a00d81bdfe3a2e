// SPDX-License-Identifier: BSD-3-Clause
// COLMAP's matrix files (depth, normal and confidence maps): ASCII "W&H&C&" then W*H*C float32,
// little-endian, planar per channel (index = c*W*H + row*W + col). Nothing may follow the last '&'.
#pragma once

#include <string>
#include <vector>

namespace mvs {

class MatFile {
 public:
  MatFile() = default;
  MatFile(int width, int height, int channels, float fill = 0.0f);

  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  bool empty() const { return data_.empty(); }

  float& at(int row, int col, int channel = 0) {
    return data_[(static_cast<size_t>(channel) * height_ + row) * width_ + col];
  }
  float at(int row, int col, int channel = 0) const {
    return data_[(static_cast<size_t>(channel) * height_ + row) * width_ + col];
  }
  std::vector<float>& data() { return data_; }
  const std::vector<float>& data() const { return data_; }

 private:
  int width_ = 0;
  int height_ = 0;
  int channels_ = 0;
  std::vector<float> data_;
};

// Reads and validates: header syntax, positive sizes, exact byte count (truncated and oversized files are
// errors), `expected_channels` when > 0, and finite values. Errors name the file.
MatFile ReadMatFile(const std::string& path, int expected_channels = 0);
// The same from the file's bytes (what ReadMatFile reads); `source` names the file in errors.
MatFile ParseMatFile(const std::string& bytes, const std::string& source, int expected_channels = 0);

// Writes to "<path>.tmp" and renames, so a reader never sees a half-written map. Rejects non-finite values.
void WriteMatFile(const std::string& path, const MatFile& mat);

}  // namespace mvs
