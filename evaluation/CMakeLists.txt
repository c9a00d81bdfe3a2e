# SPDX-License-Identifier: BSD-3-Clause
# Scores against ground truth: depth maps (per view, pooled) and point clouds (vs clouds or sampled meshes).
add_library(mvs_evaluation
  depth_metrics.cc
  depth_report.cc
  nearest_neighbor.cc
  mesh_sampling.cc
  point_triangle_distance.cc
  cloud_metrics.cc
  cloud_evaluation.cc
  covisibility.cc
  miss_budget.cc)
target_include_directories(mvs_evaluation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_evaluation PUBLIC mvs_fusion_bridge mvs_view_selection mvs_colmap_formats Eigen3::Eigen
                      PRIVATE nanoflann::nanoflann Threads::Threads)

mvs_add_test(evaluation_test
  SOURCES depth_metrics_test.cc nearest_neighbor_test.cc mesh_sampling_test.cc point_triangle_distance_test.cc
          cloud_metrics_test.cc cloud_evaluation_test.cc depth_report_test.cc covisibility_test.cc miss_budget_test.cc
  LIBS mvs_evaluation mvs_fusion_bridge_testing
  LABELS unit)

# Registering RGB-D ground truth to its images (evaluate_network's TUM pairs): robust least squares with Ceres.
find_package(Ceres REQUIRED)
# Debian's static Ceres names ATLAS's libf77blas and libatlas on its link interface (its build machine had
# ATLAS). Linked directly, their sgemm_ shadows the system BLAS (OpenBLAS) that LibTorch is meant to get, and
# torch::mm runs 8x slower. Ceres needs only the Fortran BLAS symbols, which libblas.so.3 provides.
get_target_property(MVS_CERES_LINKS Ceres::ceres INTERFACE_LINK_LIBRARIES)
list(FILTER MVS_CERES_LINKS EXCLUDE REGEX "/lib(f77blas|atlas)\\.so")
set_target_properties(Ceres::ceres PROPERTIES INTERFACE_LINK_LIBRARIES "${MVS_CERES_LINKS}")
target_sources(mvs_evaluation PRIVATE photometric_pose_refinement.cc)
target_link_libraries(mvs_evaluation PUBLIC opencv_core PRIVATE Ceres::ceres opencv_imgproc)
mvs_add_test(photometric_pose_refinement_test SOURCES photometric_pose_refinement_test.cc LIBS mvs_evaluation
             LABELS unit)
