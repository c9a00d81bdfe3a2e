# SPDX-License-Identifier: BSD-3-Clause
# Stereo methods behind one interface (depth_method.h): the network and the classical plane sweep, each
# registering itself. Linked whole (WHOLE_ARCHIVE) wherever it is used, so that the registrations, which nothing
# names, are not dropped by the linker.
add_library(mvs_depth_methods STATIC
  depth_method.cc
  method_options_section.cc
  point_mvsnet_method.cc
  plane_sweep_stereo.cc
  semi_global_aggregation.cc
  plane_sweep_method.cc
  photometric_refinement.cc)
target_include_directories(mvs_depth_methods PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_depth_methods PUBLIC mvs_pointmvsnet opencv_core Boost::program_options PRIVATE opencv_imgproc)
add_library(mvs_depth_methods_whole INTERFACE)
target_link_libraries(mvs_depth_methods_whole INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,mvs_depth_methods>")

mvs_add_test(depth_methods_test SOURCES plane_sweep_stereo_test.cc semi_global_aggregation_test.cc depth_method_test.cc
             photometric_refinement_test.cc
             LIBS mvs_depth_methods_whole opencv_imgcodecs LABELS unit)
