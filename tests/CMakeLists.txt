# SPDX-License-Identifier: BSD-3-Clause
# Whole-pipeline tests through the real COLMAP binary (unit tests sit beside the code they test).
add_subdirectory(e2e)
add_subdirectory(fuzz)    # libFuzzer targets of the binary readers (clang, build/fuzz), label "fuzz"
add_subdirectory(slurm)   # sharded stereo on a real one-node Slurm cluster on localhost (scripts/slurm/), label "slurm"
add_subdirectory(install) # cmake --install into a temporary prefix, the demo from there, cpack -G DEB
# LICENSE is BSD-3-Clause and every source file says so (SPDX line).
add_test(NAME licence_headers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/licence_headers.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(licence_headers PROPERTIES LABELS unit TIMEOUT 60)
# The include graph points downwards, LibTorch stays in pointmvsnet/, product sources include no research tool.
add_test(NAME include_graph COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/include_graph.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(include_graph PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME include_graph_self_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/include_graph.sh --self-check)
set_tests_properties(include_graph_self_check PROPERTIES LABELS unit TIMEOUT 120)
# Every C++ source is in the format of .clang-format.
add_test(NAME format_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(format_check PROPERTIES LABELS unit TIMEOUT 300)
