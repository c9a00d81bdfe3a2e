// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/methods/point_mvsnet_method.h"

#include "pointmvsnet/methods/depth_method.h"

#include <filesystem>
#include <stdexcept>

namespace mvs {
namespace {

class PointMVSNetMethod : public DepthMethod {
 public:
  explicit PointMVSNetMethod(const PointMVSNetMethodOptions& options) : weights_path_(options.weights_path) {
    if (!std::filesystem::exists(weights_path_)) {
      throw std::runtime_error(weights_path_ +
                               ": weights file not found (train with `colmap_pointmvsnet train` "
                               "or pass --PointMVSNet.weights_path)");
    }
    estimator_ = DepthEstimator::Create(options.network, weights_path_);
  }
  DepthEstimate Estimate(const InputView& reference, const std::vector<InputView>& sources, double depth_min,
                         double depth_max) const override {
    return estimator_->Estimate(reference, sources, depth_min, depth_max);
  }
  bool RefinedPhotometrically() const override { return true; }  // coarse on real images (docs/quality.md)
  std::string Description() const override {
    return "Network: " + weights_path_ + " (" + std::to_string(estimator_->NumParameters()) + " parameters) on " +
           estimator_->DeviceName();
  }

 private:
  std::string weights_path_;
  std::unique_ptr<DepthEstimator> estimator_;
};

std::unique_ptr<DepthMethod> CreatePointMVSNet(const DepthMethodOptions& options) {
  return std::make_unique<PointMVSNetMethod>(options.Get<PointMVSNetMethodOptions>());
}

}  // namespace

MVS_REGISTER_DEPTH_METHOD("point_mvsnet", CreatePointMVSNet,
                          DepthMethodTraits{/*learned=*/true, /*sweeps_planes=*/false});

}  // namespace mvs
