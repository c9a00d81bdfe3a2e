// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/weights_file.h"

#include "colmap_plugin/formats/file_digest.h"

#include "colmap_plugin/formats/workspace.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mvs {
namespace {

WeightsDtype DtypeOf(torch::ScalarType type) {
  if (type == torch::kFloat32) return WeightsDtype::kFloat32;
  if (type == torch::kInt64) return WeightsDtype::kInt64;
  throw std::invalid_argument(std::string("weights file: unsupported tensor type ") + c10::toString(type));
}

std::string DtypeName(torch::ScalarType type) { return WeightsDtypeName(DtypeOf(type)); }

std::string ShapeText(const torch::IntArrayRef& shape) {
  std::ostringstream out;
  out << "[";
  for (size_t i = 0; i < shape.size(); ++i) out << (i ? ", " : "") << shape[i];
  out << "]";
  return out.str();
}

}  // namespace

const torch::Tensor* WeightsFile::Find(const std::string& name) const {
  for (const auto& [key, tensor] : tensors)
    if (key == name) return &tensor;
  return nullptr;
}

void WriteWeightsFile(const std::string& path, const WeightsFile& file) {
  std::string tensors;
  for (const auto& [name, tensor] : file.tensors) {
    const torch::Tensor data = tensor.detach().to(torch::kCPU).contiguous();
    tensors += WeightsTensorHeader(name, DtypeOf(data.scalar_type()), data.sizes().vec());
    tensors.append(static_cast<const char*>(data.data_ptr()), data.nbytes());
  }
  std::map<std::string, std::string> metadata = file.metadata;
  metadata[kTensorsSha256Key] = Sha256Hex(tensors);
  WriteFileAtomically(path, WeightsFileHeader(file.kind, file.config, metadata, file.tensors.size()) + tensors);
}

WeightsFile ReadWeightsFile(const std::string& path) {
  if (std::filesystem::is_directory(path)) throw std::runtime_error(path + ": is a folder, not a weights file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the weights file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path + ": cannot read the weights file");
  // Everything is checked here, the data of every tensor lying within the file included, before any
  // tensor is allocated.
  WeightsFileRecords records = ParseWeightsFile(bytes, path);
  WeightsFile file;
  file.version = records.version;
  file.kind = std::move(records.kind);
  file.config = records.config;
  file.metadata = std::move(records.metadata);
  file.tensors.reserve(records.tensors.size());
  for (WeightsTensorRecord& record : records.tensors) {
    const torch::ScalarType type = record.dtype == WeightsDtype::kFloat32 ? torch::kFloat32 : torch::kInt64;
    torch::Tensor tensor = torch::empty(record.shape, torch::TensorOptions().dtype(type));
    if (record.data_bytes > 0) std::memcpy(tensor.data_ptr(), bytes.data() + record.data_offset, record.data_bytes);
    file.tensors.emplace_back(std::move(record.name), tensor);
  }
  return file;
}

std::vector<std::pair<std::string, torch::Tensor>> ModuleTensors(const torch::nn::Module& module) {
  std::vector<std::pair<std::string, torch::Tensor>> tensors;
  for (const auto& item : module.named_parameters(true))
    tensors.emplace_back("model/" + item.key(), item.value().detach().to(torch::kCPU));
  for (const auto& item : module.named_buffers(true))
    tensors.emplace_back("model/" + item.key(), item.value().detach().to(torch::kCPU));
  return tensors;
}

void LoadModuleTensors(const WeightsFile& file, torch::nn::Module& module, const std::string& path,
                       std::vector<std::string>* left_out) {
  std::map<std::string, torch::Tensor> targets;
  for (const auto& item : module.named_parameters(true)) targets["model/" + item.key()] = item.value();
  for (const auto& item : module.named_buffers(true)) targets["model/" + item.key()] = item.value();
  std::vector<std::string> problems;
  std::set<std::string> seen;
  for (const auto& [name, tensor] : file.tensors) {
    if (name.rfind("model/", 0) != 0) continue;
    seen.insert(name);
    const auto target = targets.find(name);
    if (target == targets.end()) {
      problems.push_back("unexpected tensor '" + name + "'");
    } else if (target->second.sizes() != tensor.sizes()) {
      problems.push_back("tensor '" + name + "' has shape " + ShapeText(tensor.sizes()) + ", the network expects " +
                         ShapeText(target->second.sizes()));
    } else if (target->second.scalar_type() != tensor.scalar_type()) {
      problems.push_back("tensor '" + name + "' has type " + DtypeName(tensor.scalar_type()) +
                         ", the network expects " + DtypeName(target->second.scalar_type()));
    }
  }
  for (const auto& [name, tensor] : targets)
    if (!seen.count(name)) problems.push_back("missing tensor '" + name + "'");
  if (left_out != nullptr) {
    *left_out = problems;
    problems.clear();
  }
  if (!problems.empty()) {
    std::string message =
        path + ": the weights do not fit the network (" + std::to_string(problems.size()) + " problems):";
    for (const std::string& problem : problems) message += "\n  " + problem;
    throw std::runtime_error(message);
  }
  torch::NoGradGuard no_grad;
  for (const auto& [name, tensor] : file.tensors) {
    if (name.rfind("model/", 0) != 0) continue;
    const auto target = targets.find(name);
    if (target == targets.end() || target->second.sizes() != tensor.sizes() ||
        target->second.scalar_type() != tensor.scalar_type())
      continue;  // only with left_out, which lists it
    target->second.copy_(tensor.to(target->second.device()));
  }
}

}  // namespace mvs
