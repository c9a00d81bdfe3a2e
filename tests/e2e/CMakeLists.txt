# SPDX-License-Identifier: BSD-3-Clause
add_library(mvs_e2e_support STATIC e2e_support.cc)
target_include_directories(mvs_e2e_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_e2e_support PUBLIC mvs_synthetic mvs_fusion_bridge mvs_evaluation mvs_colmap_formats)
target_compile_definitions(mvs_e2e_support PRIVATE MVS_SOURCE_ROOT="${PROJECT_SOURCE_ROOT}")

mvs_add_test(pipeline_e2e_test
  SOURCES foundation_e2e_test.cc network_pipeline_test.cc
  LIBS mvs_e2e_support
  LABELS e2e
  WHOLE_BINARY)

mvs_add_test(stereo_command_test
  SOURCES stereo_command_test.cc stereo_bad_input_test.cc workspace_bad_input_test.cc method_interface_test.cc
          fronto_parallel_method.cc
  LIBS mvs_e2e_support mvs_commands
  LABELS e2e
  WHOLE_BINARY)
add_dependencies(stereo_command_test colmap_pointmvsnet)
add_dependencies(pipeline_e2e_test colmap_pointmvsnet)
