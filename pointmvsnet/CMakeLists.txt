# SPDX-License-Identifier: BSD-3-Clause
# mvs_pointmvsnet: the network in LibTorch. Torch stays PRIVATE: the public header depth_estimator.h and
# training/trainer.h carry no torch types, so other libraries compile without its headers.
add_library(mvs_pointmvsnet
  network_config.cc
  libtorch_version.cc
  network/feature_net.cc
  network/view_geometry.cc
  network/fused_variance.cc
  network/coarse_depth.cc
  network/point_flow.cc
  point_mvsnet.cc
  weights_file.cc
  weights_file_format.cc
  image_size.cc
  view_input.cc
  depth_estimator.cc
  training/trainer.cc
  training/photometric_loss.cc
  compute_peak.cc)
target_include_directories(mvs_pointmvsnet PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_pointmvsnet
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE mvs_colmap_formats ${TORCH_LIBRARIES} Threads::Threads)

# The tests use the LibTorch side directly (modules, geometry), so they link torch themselves.
mvs_add_test(pointmvsnet_test
 SOURCES network/network_test.cc network/fused_variance_test.cc point_mvsnet_test.cc image_size_test.cc
         training/trainer_test.cc training/photometric_loss_test.cc
 LIBS mvs_pointmvsnet ${TORCH_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs
 LABELS unit)
add_subdirectory(methods)
add_subdirectory(training)
add_subdirectory(research)
