# SPDX-License-Identifier: BSD-3-Clause
add_library(mvs_colmap_formats
  camera.cc
  sparse_model.cc
  sparse_model_writer.cc
  mat_file.cc
  workspace.cc
  file_lock.cc
  option_values.cc
  ply.cc
  map_record.cc
  file_digest.cc
  map_kinds.cc
  key_value_file.cc)
target_include_directories(mvs_colmap_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_colmap_formats PUBLIC Eigen3::Eigen PRIVATE OpenSSL::Crypto)

mvs_add_test(colmap_formats_test
  SOURCES camera_test.cc sparse_model_test.cc mat_file_test.cc workspace_test.cc file_lock_test.cc ply_test.cc map_record_test.cc
          file_digest_test.cc key_value_file_test.cc
  LIBS mvs_colmap_formats
  LABELS unit)
