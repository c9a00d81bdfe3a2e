// SPDX-License-Identifier: BSD-3-Clause
// The weights file: versioned, self-describing, with the network configuration stored beside the tensors.
// Its layout, and the parsing of everything but the tensor values, is weights_file_format.h (no LibTorch);
// this file turns the parsed tensor table into tensors and back.
//
// A checkpoint is the same file with kind=checkpoint, the optimiser state as tensors named
// "optimizer/<parameter name>/<state>" and counters in the metadata.
#pragma once

#include "pointmvsnet/network_config.h"
#include "pointmvsnet/weights_file_format.h"

#include <torch/torch.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace mvs {

struct WeightsFile {
  int version = kWeightsFileVersion;
  std::string kind = "weights";
  NetworkConfig config;
  std::map<std::string, std::string> metadata;
  std::vector<std::pair<std::string, torch::Tensor>> tensors;  // in file order

  const torch::Tensor* Find(const std::string& name) const;
};

void WriteWeightsFile(const std::string& path, const WeightsFile& file);
// Throws std::runtime_error naming `path` and the problem (not a weights file, newer version, truncated).
WeightsFile ReadWeightsFile(const std::string& path);

// The parameters and buffers of `module` as tensors "model/<name>" (CPU copies).
std::vector<std::pair<std::string, torch::Tensor>> ModuleTensors(const torch::nn::Module& module);
// Copies "model/<name>" tensors into `module`; every parameter and buffer must be present with its shape
// and nothing else may be there, else one error lists every missing, unexpected and mis-shaped tensor.
// With `left_out`, a network of another architecture takes only the tensors that fit it by name and shape
// (fine-tuning a changed layer); the rest of the file and of the module are listed there instead.
void LoadModuleTensors(const WeightsFile& file, torch::nn::Module& module, const std::string& path,
                       std::vector<std::string>* left_out = nullptr);

}  // namespace mvs
