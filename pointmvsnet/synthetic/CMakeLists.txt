# SPDX-License-Identifier: BSD-3-Clause
# mvs_synthetic: scenes with exact ground truth for tests, demos and training (OpenCV + Eigen, no LibTorch).
add_library(mvs_synthetic
  random.cc
  texture_library.cc
  triangle_mesh.cc
  camera_paths.cc
  scene.cc
  scene_generator.cc
  renderer.cc
  scene_folder.cc
  sparse_gt_check.cc)
target_include_directories(mvs_synthetic PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_synthetic PUBLIC mvs_colmap_formats Eigen3::Eigen ${OpenCV_LIBS} Threads::Threads)
target_include_directories(mvs_synthetic SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

mvs_add_test(synthetic_test
  SOURCES texture_library_test.cc renderer_test.cc scene_generator_test.cc scene_folder_test.cc
  LIBS mvs_synthetic
  LABELS unit)

# End to end through the real COLMAP binary (SIFT, matching, point_triangulator, image_undistorter via
# scripts/sparse_from_known_poses.sh): about half a minute, so labelled e2e, not unit.
mvs_add_test(synthetic_sfm_test
  SOURCES sparse_from_known_poses_test.cc
  LIBS mvs_synthetic
  LABELS e2e)

# Developer tools, not installed: render a scene without the full executable, and compare a COLMAP
# workspace's sparse points with the ground-truth depth maps.
add_executable(synthetic_render_tool tools/render_tool.cc)
target_link_libraries(synthetic_render_tool PRIVATE mvs_synthetic)
add_executable(synthetic_sparse_gt_check tools/sparse_gt_check.cc)
target_link_libraries(synthetic_sparse_gt_check PRIVATE mvs_synthetic)
