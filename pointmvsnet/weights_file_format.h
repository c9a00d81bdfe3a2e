// SPDX-License-Identifier: BSD-3-Clause
// The torch-free half of the weights file (weights_file.h): its text layout and its tensor table, parsed from
// and written to bytes, so that the format can be checked (and fuzzed: tests/fuzz) without LibTorch.
//
//   PMVSNET-WEIGHTS\n version=1\n kind=<weights|checkpoint>\n
//   [config]\n <NetworkConfig::ToText()> [metadata]\n <key=value lines> tensors=<count>\n
//   then per tensor: "<name> <float32|int64> <ndim> <d0> <d1> ...\n" followed by the raw little-endian data.
//   The metadata's tensors_sha256 is the digest of the tensor part.
#pragma once

#include "pointmvsnet/network_config.h"

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace mvs {

constexpr int kWeightsFileVersion = 1;
// The metadata key of the SHA-256 (hex) of every byte after the tensors= line: the writer sets it, and the parser
// refuses a file whose tensors do not match it (a file without it, written before, is read as it is).
constexpr const char* kTensorsSha256Key = "tensors_sha256";

enum class WeightsDtype { kFloat32, kInt64 };
std::string WeightsDtypeName(WeightsDtype dtype);  // "float32" | "int64"
size_t WeightsDtypeSize(WeightsDtype dtype);       // bytes per element

// One entry of the tensor table: its header line, and where its data lie in the file's bytes.
struct WeightsTensorRecord {
  std::string name;
  WeightsDtype dtype = WeightsDtype::kFloat32;
  std::vector<int64_t> shape;
  size_t data_offset = 0;  // into the bytes given to ParseWeightsFile
  size_t data_bytes = 0;   // elements (the product of the shape) times the element size
};

// A weights file without its tensor values.
struct WeightsFileRecords {
  int version = kWeightsFileVersion;
  std::string kind = "weights";
  NetworkConfig config;
  std::map<std::string, std::string> metadata;
  std::vector<WeightsTensorRecord> tensors;  // in file order
};

// Parses and checks everything but the tensor values: magic line, version, kind, configuration, metadata and the
// tensor table, whose data must lie within `bytes`. Throws std::runtime_error naming `source` and the problem
// (not a weights file, newer version, malformed line, truncated, tensors that do not match their digest).
WeightsFileRecords ParseWeightsFile(const std::string& bytes, const std::string& source);

// The writer's half: everything before the first tensor, and one tensor's header line (its data follow it).
// Throw std::invalid_argument for metadata or names that the format cannot hold.
std::string WeightsFileHeader(const std::string& kind, const NetworkConfig& config,
                              const std::map<std::string, std::string>& metadata, size_t num_tensors);
std::string WeightsTensorHeader(const std::string& name, WeightsDtype dtype, const std::vector<int64_t>& shape);

}  // namespace mvs
