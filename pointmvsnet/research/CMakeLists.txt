# SPDX-License-Identifier: BSD-3-Clause
# mvs_research: what only judges the network, for benchmark_network; plane_scene.h is the scene of the benchmark and
# of the network's tests. No product library includes it (tests/include_graph.sh).
add_library(mvs_research network_benchmark.cc)
target_include_directories(mvs_research PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_research PUBLIC mvs_pointmvsnet mvs_depth_methods_whole mvs_colmap_formats opencv_core
                      PRIVATE opencv_imgproc opencv_imgcodecs)
