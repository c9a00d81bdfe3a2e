# SPDX-License-Identifier: BSD-3-Clause
# From depth maps to fused.ply: normals, photometric and geometric filters, COLMAP's stereo_fusion.
add_library(mvs_fusion_bridge
  depth_sampling.cc
  normals.cc
  photometric_filter.cc
  geometric_filter.cc
  filter_record.cc
  subprocess.cc
  colmap_fusion.cc)
target_include_directories(mvs_fusion_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_fusion_bridge PUBLIC mvs_colmap_formats mvs_view_selection Eigen3::Eigen Threads::Threads
                                               opencv_core)

# Analytic test scenes (textured planes seen by PINHOLE cameras), shared by this folder's and evaluation's tests.
add_library(mvs_fusion_bridge_testing STATIC testing/plane_scene.cc)
target_include_directories(mvs_fusion_bridge_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_fusion_bridge_testing PUBLIC mvs_fusion_bridge opencv_core opencv_imgcodecs)

mvs_add_test(fusion_bridge_test
  SOURCES depth_sampling_test.cc normals_test.cc photometric_filter_test.cc geometric_filter_test.cc subprocess_test.cc
          colmap_fusion_test.cc
  LIBS mvs_fusion_bridge mvs_fusion_bridge_testing
  LABELS unit)
