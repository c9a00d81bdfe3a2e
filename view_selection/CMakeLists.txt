# SPDX-License-Identifier: BSD-3-Clause
# Which source views and which depth range dense stereo uses for each reference view.
add_library(mvs_view_selection
  view_score.cc
  depth_range.cc
  stereo_view_plan.cc)
target_include_directories(mvs_view_selection PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_view_selection PUBLIC mvs_colmap_formats Eigen3::Eigen PRIVATE opencv_imgcodecs)

mvs_add_test(view_selection_test
  SOURCES view_score_test.cc depth_range_test.cc
  LIBS mvs_view_selection
  LABELS unit)
