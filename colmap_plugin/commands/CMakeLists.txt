# SPDX-License-Identifier: BSD-3-Clause
# mvs_command_line: what the commands of both executables share (options, presets, project files, dispatch, the
# stereo's and the filters' options, pictures). The research tools' commands (pointmvsnet/research/commands/) link
# it, not the product's commands.
set(MVS_COMMAND_LINE_SOURCES command.cc option_hints.cc project_file.cc refinement_options.cc stereo_options.cc
    fusion_options.cc picture.cc)
add_library(mvs_command_line ${MVS_COMMAND_LINE_SOURCES})
target_include_directories(mvs_command_line PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_command_line PUBLIC mvs_stereo mvs_fusion_bridge mvs_colmap_formats mvs_depth_methods_whole
                      Boost::program_options opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)

# One file per command; each registers itself (command.h), so new commands need no edit here. The commands
# are an object library so that tests can run them in-process (the registrations come along).
file(GLOB MVS_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER MVS_COMMAND_SOURCES EXCLUDE REGEX "(_test|/main)\\.cc$")
foreach(source ${MVS_COMMAND_LINE_SOURCES})
  list(REMOVE_ITEM MVS_COMMAND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${source})
endforeach()
add_library(mvs_commands OBJECT ${MVS_COMMAND_SOURCES})
target_include_directories(mvs_commands PUBLIC ${PROJECT_SOURCE_DIR})
set_source_files_properties(version_report.cc PROPERTIES COMPILE_DEFINITIONS MVS_VERSION="${PROJECT_VERSION}")
target_link_libraries(mvs_commands PUBLIC mvs_command_line mvs_stereo mvs_colmap_formats mvs_view_selection
                      mvs_fusion_bridge mvs_evaluation mvs_depth_methods_whole mvs_pointmvsnet mvs_training
                      mvs_training_runs Boost::program_options opencv_imgcodecs OpenSSL::Crypto)

add_executable(colmap_pointmvsnet main.cc)
target_link_libraries(colmap_pointmvsnet PRIVATE mvs_commands)
install(TARGETS colmap_pointmvsnet RUNTIME DESTINATION bin)
# jemalloc (Debian: libjemalloc2) replaces glibc's malloc when found: see docs/benchmark.md for why.
find_library(MVS_JEMALLOC_LIBRARY NAMES jemalloc libjemalloc.so.2)
if(MVS_JEMALLOC_LIBRARY)
  target_link_libraries(colmap_pointmvsnet PRIVATE ${MVS_JEMALLOC_LIBRARY})
  target_compile_definitions(colmap_pointmvsnet PRIVATE MVS_WITH_JEMALLOC)
  message(STATUS "colmap_pointmvsnet uses jemalloc: ${MVS_JEMALLOC_LIBRARY}")
else()
  message(STATUS "colmap_pointmvsnet uses glibc malloc (apt install libjemalloc2 for faster runs)")
endif()

file(GLOB MVS_COMMAND_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(MVS_COMMAND_TESTS)
  mvs_add_test(commands_test SOURCES ${MVS_COMMAND_TESTS} LIBS mvs_commands mvs_fusion_bridge_testing LABELS unit)
endif()
