# SPDX-License-Identifier: BSD-3-Clause
# mvs_research: what only makes or judges the shipped weights: benchmark_network's measurements
# (network_benchmark.h), benchmark_stereo's (stereo_benchmark.h), export_real_scene's real scenes
# (real_scene_export.h), the real validation's tables (fused_comparison_table.h), COLMAP's SfM on known poses
# (known_pose_sfm.h); plane_scene.h is the scene of the
# benchmark and of the network's tests. No product library includes it (tests/include_graph.sh).
add_library(mvs_research network_benchmark.cc real_scene_export.cc fused_comparison_table.cc stereo_benchmark.cc
            middlebury_scene.cc scratch_workspace.cc known_pose_sfm.cc)
target_include_directories(mvs_research PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_research PUBLIC mvs_fusion_bridge mvs_evaluation mvs_pointmvsnet mvs_depth_methods_whole mvs_training mvs_colmap_formats
                      opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)

mvs_add_test(research_test SOURCES fused_comparison_table_test.cc stereo_benchmark_test.cc middlebury_scene_test.cc
             known_pose_sfm_test.cc LIBS mvs_research
             mvs_fusion_bridge_testing LABELS unit)
add_dependencies(research_test colmap_pointmvsnet)  # benchmark_stereo's test runs it
