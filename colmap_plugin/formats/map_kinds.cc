// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/map_kinds.h"

#include <algorithm>
#include <mutex>
#include <stdexcept>

namespace mvs {
namespace {

std::mutex& RegisteredMutex() {
  static std::mutex mutex;
  return mutex;
}

std::vector<std::string>& Registered() {
  static std::vector<std::string> kinds;
  return kinds;
}

bool IsBuiltInCandidate(const std::string& kind) {
  if (kind == kUnrefinedMapKind || kind == "sweep") return true;
  if (kind.rfind("sweep_", 0) != 0 || kind.size() == 6 || kind[6] == '0') return false;
  return std::all_of(kind.begin() + 6, kind.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

std::string SweepMapKind(size_t k) { return k == 0 ? "sweep" : "sweep_" + std::to_string(k); }

bool IsCandidateMapKind(const std::string& kind) {
  if (IsBuiltInCandidate(kind)) return true;
  std::lock_guard<std::mutex> lock(RegisteredMutex());
  const std::vector<std::string>& registered = Registered();
  return std::find(registered.begin(), registered.end(), kind) != registered.end();
}

std::vector<std::string> CandidateMapKinds(size_t num_sweeps) {
  std::vector<std::string> kinds = {kUnrefinedMapKind};
  for (size_t k = 0; k < num_sweeps; ++k) kinds.push_back(SweepMapKind(k));
  std::lock_guard<std::mutex> lock(RegisteredMutex());
  kinds.insert(kinds.end(), Registered().begin(), Registered().end());
  return kinds;
}

CandidateMapKindRegistration::CandidateMapKindRegistration(std::string kind) : kind_(std::move(kind)) {
  const bool well_formed = !kind_.empty() && std::all_of(kind_.begin(), kind_.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
  if (!well_formed) throw std::invalid_argument("map kind '" + kind_ + "': lower-case letters, digits and '_' only");
  if (kind_ == kPhotometricMapKind || kind_ == kGeometricMapKind || IsCandidateMapKind(kind_)) {
    throw std::invalid_argument("map kind '" + kind_ + "' exists already");
  }
  std::lock_guard<std::mutex> lock(RegisteredMutex());
  Registered().push_back(kind_);
}

CandidateMapKindRegistration::~CandidateMapKindRegistration() {
  std::lock_guard<std::mutex> lock(RegisteredMutex());
  std::vector<std::string>& registered = Registered();
  registered.erase(std::remove(registered.begin(), registered.end(), kind_), registered.end());
}

}  // namespace mvs
