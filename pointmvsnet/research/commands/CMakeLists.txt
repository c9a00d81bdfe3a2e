# SPDX-License-Identifier: BSD-3-Clause
# colmap_pointmvsnet_research: the research tools' commands (rendering scenes, exporting real ones, scoring and
# benchmarking the network, the real-scene comparison, figures). One file per command, each registering itself
# (colmap_plugin/commands/command.h); the user's binary, colmap_pointmvsnet, links none of them.
file(GLOB MVS_RESEARCH_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER MVS_RESEARCH_COMMAND_SOURCES EXCLUDE REGEX "(_test|/main)\\.cc$")
add_library(mvs_research_commands OBJECT ${MVS_RESEARCH_COMMAND_SOURCES})
target_include_directories(mvs_research_commands PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_research_commands PUBLIC mvs_command_line mvs_research mvs_stereo mvs_synthetic
                      mvs_training mvs_training_runs mvs_colmap_formats mvs_fusion_bridge mvs_evaluation
                      Boost::program_options opencv_imgcodecs)

add_executable(colmap_pointmvsnet_research main.cc)
target_link_libraries(colmap_pointmvsnet_research PRIVATE mvs_research_commands)
install(TARGETS colmap_pointmvsnet_research RUNTIME DESTINATION bin)

file(GLOB MVS_RESEARCH_COMMAND_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(REMOVE_ITEM MVS_RESEARCH_COMMAND_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/compare_fused_test.cc)
mvs_add_test(research_commands_test SOURCES ${MVS_RESEARCH_COMMAND_TESTS}
             LIBS mvs_research_commands mvs_fusion_bridge_testing LABELS unit)
# compare_fused through the real COLMAP (SfM, fusion): about a minute, so e2e.
mvs_add_test(compare_fused_test SOURCES compare_fused_test.cc LIBS mvs_research_commands LABELS e2e WHOLE_BINARY)
