// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/weights_file_format.h"

#include "colmap_plugin/formats/file_digest.h"

#include <algorithm>
#include <charconv>
#include <sstream>
#include <stdexcept>

namespace mvs {
namespace {

const char kMagic[] = "PMVSNET-WEIGHTS";

// std::getline over a string: the next line without its '\n', false at the end.
class LineReader {
 public:
  explicit LineReader(const std::string& bytes) : bytes_(bytes) {}
  bool Next(std::string* line) {
    if (pos_ >= bytes_.size()) return false;
    size_t end = bytes_.find('\n', pos_);
    if (end == std::string::npos) end = bytes_.size();
    line->assign(bytes_, pos_, end - pos_);
    pos_ = end < bytes_.size() ? end + 1 : end;
    return true;
  }
  size_t pos() const { return pos_; }
  void Skip(size_t n) { pos_ += n; }

 private:
  const std::string& bytes_;
  size_t pos_ = 0;
};

// A whole line's field as a non-negative integer ("12"; not "", "+1", "1x", "99999999999999999999").
bool ParseCount(const std::string& text, int64_t* value) {
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, *value);
  return error == std::errc() && ptr == end && *value >= 0;
}

}  // namespace

std::string WeightsDtypeName(WeightsDtype dtype) { return dtype == WeightsDtype::kFloat32 ? "float32" : "int64"; }

size_t WeightsDtypeSize(WeightsDtype dtype) { return dtype == WeightsDtype::kFloat32 ? 4 : 8; }

WeightsFileRecords ParseWeightsFile(const std::string& bytes, const std::string& path) {
  auto fail = [&path](const std::string& message) { throw std::runtime_error(path + ": " + message); };
  LineReader in(bytes);
  std::string line;
  if (!in.Next(&line) || line != kMagic) fail("not a Point-MVSNet weights file (bad magic line)");
  WeightsFileRecords file;
  if (!in.Next(&line) || line.rfind("version=", 0) != 0) fail("missing version line");
  int64_t version = 0;
  if (!ParseCount(line.substr(8), &version)) fail("bad version line '" + line + "'");
  if (version < 1 || version > kWeightsFileVersion)
    fail("weights file version " + line.substr(8) + " is not supported (this build reads up to " +
         std::to_string(kWeightsFileVersion) + ")");
  file.version = static_cast<int>(version);
  if (!in.Next(&line) || line.rfind("kind=", 0) != 0) fail("missing kind line");
  file.kind = line.substr(5);
  if (!in.Next(&line) || line != "[config]") fail("missing [config] section");
  std::string config_text;
  bool saw_metadata = false;
  while (in.Next(&line)) {
    if (line == "[metadata]") {
      saw_metadata = true;
      break;
    }
    config_text += line + "\n";
  }
  if (!saw_metadata) fail("missing [metadata] section");
  file.config = NetworkConfig::FromText(config_text, path);
  int64_t count = -1;
  while (in.Next(&line)) {
    if (line.rfind("tensors=", 0) == 0) {
      if (!ParseCount(line.substr(8), &count)) fail("bad tensor count line '" + line + "'");
      break;
    }
    const size_t eq = line.find('=');
    if (eq == std::string::npos) fail("bad metadata line '" + line + "'");
    file.metadata[line.substr(0, eq)] = line.substr(eq + 1);
  }
  if (count < 0) fail("missing tensors= line");
  const size_t tensors_begin = in.pos();
  for (int64_t i = 0; i < count; ++i) {
    if (!in.Next(&line)) fail("truncated: expected " + std::to_string(count) + " tensors, found " + std::to_string(i));
    std::istringstream header(line);
    WeightsTensorRecord tensor;
    std::string dtype;
    int ndim = -1;
    header >> tensor.name >> dtype >> ndim;
    if (!header || ndim < 0 || ndim > 8) fail("bad tensor header '" + line + "'");
    tensor.shape.resize(ndim);
    for (int64_t& d : tensor.shape) {
      header >> d;
      if (!header || d < 0) fail("bad shape in tensor header '" + line + "'");
    }
    if (dtype == "float32")
      tensor.dtype = WeightsDtype::kFloat32;
    else if (dtype == "int64")
      tensor.dtype = WeightsDtype::kInt64;
    else
      fail("tensor '" + tensor.name + "' has unsupported type '" + dtype + "'");
    // The data must fit in what is left of the file; checked factor by factor, so that a huge shape neither
    // overflows nor makes ReadWeightsFile allocate it.
    tensor.data_offset = in.pos();
    const size_t left = bytes.size() - tensor.data_offset;
    const bool empty = std::find(tensor.shape.begin(), tensor.shape.end(), 0) != tensor.shape.end();
    tensor.data_bytes = empty ? 0 : WeightsDtypeSize(tensor.dtype);
    for (int64_t d : tensor.shape) {
      if (tensor.data_bytes > 0 && static_cast<uint64_t>(d) > left / tensor.data_bytes) {
        fail("truncated in the data of tensor '" + tensor.name + "' (its header '" + line +
             "' asks for more than the " + std::to_string(left) + " bytes left in the file)");
      }
      tensor.data_bytes *= static_cast<size_t>(d);
    }
    if (tensor.data_bytes > left) {
      fail("truncated in the data of tensor '" + tensor.name + "' (" + std::to_string(tensor.data_bytes) + " bytes, " +
           std::to_string(left) + " left in the file)");
    }
    in.Skip(tensor.data_bytes);
    file.tensors.push_back(std::move(tensor));
  }
  // Files written since the digest was added hold the SHA-256 of everything after the tensors= line; older ones do
  // not. Checked after the table, so that a truncated file is said to be truncated.
  if (const auto recorded = file.metadata.find(kTensorsSha256Key); recorded != file.metadata.end()) {
    const std::string actual = Sha256Hex(bytes.substr(tensors_begin));
    if (actual != recorded->second) {
      fail("the tensors' SHA-256 is " + actual + " but the header records " + recorded->second +
           ": the file is damaged (download or copy it again)");
    }
  }
  return file;
}

std::string WeightsFileHeader(const std::string& kind, const NetworkConfig& config,
                              const std::map<std::string, std::string>& metadata, size_t num_tensors) {
  std::ostringstream out;
  out << kMagic << "\nversion=" << kWeightsFileVersion << "\nkind=" << kind << "\n[config]\n"
      << config.ToText() << "[metadata]\n";
  for (const auto& [key, value] : metadata) {
    if (key.find_first_of("=\n") != std::string::npos || value.find('\n') != std::string::npos)
      throw std::invalid_argument("weights file: metadata keys/values must be single lines without '='");
    out << key << "=" << value << "\n";
  }
  out << "tensors=" << num_tensors << "\n";
  return out.str();
}

std::string WeightsTensorHeader(const std::string& name, WeightsDtype dtype, const std::vector<int64_t>& shape) {
  if (name.find_first_of(" \n") != std::string::npos)
    throw std::invalid_argument("weights file: tensor name '" + name + "' contains a space or newline");
  std::ostringstream out;
  out << name << " " << WeightsDtypeName(dtype) << " " << shape.size();
  for (int64_t d : shape) out << " " << d;
  out << "\n";
  return out.str();
}

}  // namespace mvs
