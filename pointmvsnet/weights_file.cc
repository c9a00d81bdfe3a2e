#include "pointmvsnet/weights_file.h"

#include "colmap_plugin/workspace.h"

#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mvs {
namespace {

const char kMagic[] = "PMVSNET-WEIGHTS";

std::string DtypeName(torch::ScalarType type) {
  if (type == torch::kFloat32) return "float32";
  if (type == torch::kInt64) return "int64";
  throw std::invalid_argument(std::string("weights file: unsupported tensor type ") + c10::toString(type));
}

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
  std::ostringstream out;
  out << kMagic << "\nversion=" << kWeightsFileVersion << "\nkind=" << file.kind << "\n[config]\n"
      << file.config.ToText() << "[metadata]\n";
  for (const auto& [key, value] : file.metadata) {
    if (key.find_first_of("=\n") != std::string::npos || value.find('\n') != std::string::npos)
      throw std::invalid_argument("weights file: metadata keys/values must be single lines without '='");
    out << key << "=" << value << "\n";
  }
  out << "tensors=" << file.tensors.size() << "\n";
  for (const auto& [name, tensor] : file.tensors) {
    if (name.find_first_of(" \n") != std::string::npos)
      throw std::invalid_argument("weights file: tensor name '" + name + "' contains a space or newline");
    const torch::Tensor data = tensor.detach().to(torch::kCPU).contiguous();
    out << name << " " << DtypeName(data.scalar_type()) << " " << data.dim();
    for (int64_t d : data.sizes()) out << " " << d;
    out << "\n";
    out.write(static_cast<const char*>(data.data_ptr()), static_cast<std::streamsize>(data.nbytes()));
  }
  WriteFileAtomically(path, out.str());
}

WeightsFile ReadWeightsFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the weights file");
  auto fail = [&path](const std::string& message) { throw std::runtime_error(path + ": " + message); };
  std::string line;
  if (!std::getline(in, line) || line != kMagic) fail("not a Point-MVSNet weights file (bad magic line)");
  WeightsFile file;
  if (!std::getline(in, line) || line.rfind("version=", 0) != 0) fail("missing version line");
  file.version = std::stoi(line.substr(8));
  if (file.version < 1 || file.version > kWeightsFileVersion)
    fail("weights file version " + std::to_string(file.version) + " is not supported (this build reads up to " +
         std::to_string(kWeightsFileVersion) + ")");
  if (!std::getline(in, line) || line.rfind("kind=", 0) != 0) fail("missing kind line");
  file.kind = line.substr(5);
  if (!std::getline(in, line) || line != "[config]") fail("missing [config] section");
  std::string config_text;
  while (std::getline(in, line) && line != "[metadata]") config_text += line + "\n";
  if (!in) fail("missing [metadata] section");
  file.config = NetworkConfig::FromText(config_text, path);
  int64_t count = -1;
  while (std::getline(in, line)) {
    if (line.rfind("tensors=", 0) == 0) {
      count = std::stoll(line.substr(8));
      break;
    }
    const size_t eq = line.find('=');
    if (eq == std::string::npos) fail("bad metadata line '" + line + "'");
    file.metadata[line.substr(0, eq)] = line.substr(eq + 1);
  }
  if (count < 0) fail("missing tensors= line");
  for (int64_t i = 0; i < count; ++i) {
    if (!std::getline(in, line)) fail("truncated: expected " + std::to_string(count) + " tensors, found " + std::to_string(i));
    std::istringstream header(line);
    std::string name, dtype;
    int ndim = -1;
    header >> name >> dtype >> ndim;
    if (!header || ndim < 0 || ndim > 8) fail("bad tensor header '" + line + "'");
    std::vector<int64_t> shape(ndim);
    for (int64_t& d : shape) {
      header >> d;
      if (!header || d < 0) fail("bad shape in tensor header '" + line + "'");
    }
    torch::ScalarType type;
    if (dtype == "float32") type = torch::kFloat32;
    else if (dtype == "int64") type = torch::kInt64;
    else fail("tensor '" + name + "' has unsupported type '" + dtype + "'");
    torch::Tensor tensor = torch::empty(shape, torch::TensorOptions().dtype(type));
    in.read(static_cast<char*>(tensor.data_ptr()), static_cast<std::streamsize>(tensor.nbytes()));
    if (!in) fail("truncated in the data of tensor '" + name + "'");
    file.tensors.emplace_back(name, tensor);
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

void LoadModuleTensors(const WeightsFile& file, torch::nn::Module& module, const std::string& path) {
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
      problems.push_back("tensor '" + name + "' has type " + DtypeName(tensor.scalar_type()) + ", the network expects " +
                         DtypeName(target->second.scalar_type()));
    }
  }
  for (const auto& [name, tensor] : targets)
    if (!seen.count(name)) problems.push_back("missing tensor '" + name + "'");
  if (!problems.empty()) {
    std::string message = path + ": the weights do not fit the network (" + std::to_string(problems.size()) + " problems):";
    for (const std::string& problem : problems) message += "\n  " + problem;
    throw std::runtime_error(message);
  }
  torch::NoGradGuard no_grad;
  for (const auto& [name, tensor] : file.tensors) {
    if (name.rfind("model/", 0) != 0) continue;
    torch::Tensor& target = targets.at(name);
    target.copy_(tensor.to(target.device()));
  }
}

}  // namespace mvs
