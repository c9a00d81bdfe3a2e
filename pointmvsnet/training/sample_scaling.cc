// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/sample_scaling.h"

#include <opencv2/imgproc.hpp>

namespace mvs {

void ScaleSampleToNetworkSize(TrainingSample* sample, int max_image_size) {
  auto scale = [&](InputView* view) {
    const cv::Size size = NetworkImageSize(view->image.cols, view->image.rows, max_image_size);
    if (size == view->image.size()) return;
    cv::Mat resized;
    cv::resize(view->image, resized, size, 0, 0, size.width < view->image.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
    view->K = ScaleIntrinsics(view->K, view->image.cols, view->image.rows, size.width, size.height);
    view->width = size.width;
    view->height = size.height;
    view->image = resized;
  };
  scale(&sample->reference);
  for (InputView& source : sample->sources) scale(&source);
  if (!sample->depth.empty() && sample->depth.size() != sample->reference.image.size()) {
    sample->depth = ResizeNearestMap(sample->depth, sample->reference.image.size());
  }
}

}  // namespace mvs
