// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/sample_scaling.h"

#include <opencv2/imgproc.hpp>

namespace mvs {

void ScaleSampleToNetworkSize(TrainingSample* sample, int max_image_size) {
  auto scale = [&](InputView* view) {
    const cv::Size size = NetworkImageSize(view->image.cols, view->image.rows, max_image_size);
    if (size == view->image.size()) return;
    const double sx = static_cast<double>(size.width) / view->image.cols;
    const double sy = static_cast<double>(size.height) / view->image.rows;
    cv::Mat resized;
    cv::resize(view->image, resized, size, 0, 0, size.width < view->image.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
    view->image = resized;
    view->K.row(0) *= sx;
    view->K.row(1) *= sy;
  };
  scale(&sample->reference);
  for (InputView& source : sample->sources) scale(&source);
  if (!sample->depth.empty() && sample->depth.size() != sample->reference.image.size()) {
    cv::Mat resized;
    cv::resize(sample->depth, resized, sample->reference.image.size(), 0, 0, cv::INTER_NEAREST);
    sample->depth = resized;
  }
}

}  // namespace mvs
