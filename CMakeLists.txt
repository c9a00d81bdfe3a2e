# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.20)
project(colmap_pointmvsnet VERSION 0.9.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Torch headers are slow to compile (15-25 s a file): ccache makes rebuilds cheap.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Boost REQUIRED COMPONENTS program_options)
find_package(GTest REQUIRED)
find_package(Torch REQUIRED)
find_package(nanoflann REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of the weights and of the maps a filter read
# Ceres' SuiteSparse search runs FindBLAS, which takes ATLAS's libf77blas before the generic libblas when
# libatlas-base-dev is installed; linked directly, it shadows the system BLAS (evaluation/CMakeLists.txt).
# Generic: whatever libblas.so.3 points to (Debian's alternatives: OpenBLAS).
if(NOT DEFINED BLA_VENDOR)
  set(BLA_VENDOR Generic)
endif()

enable_testing()
include(GoogleTest)

# Directory with repository data that tests and demos read (textures list, small fixtures).
set(PROJECT_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

# Adds a GoogleTest executable for one library: mvs_add_test(name SOURCES ... LIBS ...)
# WHOLE_BINARY registers the binary as one CTest test, so that a suite fixture (a COLMAP SfM run, a scene)
# is built once, not once per test case.
function(mvs_add_test name)
  cmake_parse_arguments(ARG "WHOLE_BINARY" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE MVS_SOURCE_ROOT="${PROJECT_SOURCE_ROOT}"
                                             MVS_BINARY_ROOT="${CMAKE_BINARY_DIR}")
  if(ARG_WHOLE_BINARY)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  else()
    # PRE_TEST: the tests are listed when ctest runs, not right after linking, where a parallel link still holding
    # the new executable open made the listing fail ("Text file busy").
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# Libraries, bottom-up: formats, then geometry users, then the network, then the executable.
# MVS_FOLDERS restricts a build to some folders (partial builds while developing one library).
set(MVS_ALL_FOLDERS colmap_plugin/formats view_selection fusion_bridge evaluation pointmvsnet/synthetic pointmvsnet
    colmap_plugin/stereo colmap_plugin/commands pointmvsnet/research/commands tests)
set(MVS_FOLDERS "${MVS_ALL_FOLDERS}" CACHE STRING "folders to build, in dependency order")
# A build folder whose MVS_FOLDERS is the default of when it was configured follows the default as folders are
# added (a partial list set by hand stays).
if(NOT DEFINED CACHE{MVS_DEFAULT_FOLDERS} OR "${MVS_FOLDERS}" STREQUAL "${MVS_DEFAULT_FOLDERS}")
  set(MVS_FOLDERS "${MVS_ALL_FOLDERS}" CACHE STRING "folders to build, in dependency order" FORCE)
endif()
set(MVS_DEFAULT_FOLDERS "${MVS_ALL_FOLDERS}" CACHE INTERNAL "the default MVS_FOLDERS")
# A build folder configured before a folder moved keeps the old list in its cache: fall back to all folders.
foreach(folder ${MVS_FOLDERS})
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    message(WARNING "MVS_FOLDERS names ${folder}, which has no CMakeLists.txt (moved?): building all folders")
    set(MVS_FOLDERS "${MVS_ALL_FOLDERS}" CACHE STRING "folders to build, in dependency order" FORCE)
    break()
  endif()
endforeach()
foreach(folder ${MVS_FOLDERS})
  add_subdirectory(${folder})
endforeach()

# `cmake --install build --prefix P`: P/bin/colmap_pointmvsnet finds its weights in P/share/colmap_pointmvsnet
# (colmap_plugin/stereo/shipped_files.h); `cpack -G DEB` in build/ makes the Debian package of the same tree.
install(FILES weights/point_mvsnet.weights weights/point_mvsnet.weights.txt
        DESTINATION share/colmap_pointmvsnet/weights)
# The same network with batch-norm statistics of research-only photographs, as an option (docs/training.md).
install(FILES weights/research_only/point_mvsnet.weights weights/research_only/point_mvsnet.weights.txt
              weights/research_only/README.md
        DESTINATION share/colmap_pointmvsnet/weights/research_only)
install(PROGRAMS scripts/demo.sh scripts/sparse_from_known_poses.sh
        DESTINATION share/colmap_pointmvsnet/scripts)
install(DIRECTORY scripts/slurm/ DESTINATION share/colmap_pointmvsnet/scripts/slurm USE_SOURCE_PERMISSIONS
        OPTIONAL)
install(FILES README.md LICENSE DESTINATION share/doc/colmap-pointmvsnet)
# Debian's copyright file (machine-readable format) carries the licence into the package.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/LICENSE MVS_LICENSE_TEXT)
string(REGEX REPLACE "\n\n" "\n.\n" MVS_LICENSE_TEXT "${MVS_LICENSE_TEXT}")
string(REGEX REPLACE "\n" "\n " MVS_LICENSE_TEXT "${MVS_LICENSE_TEXT}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/copyright
"Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/
Upstream-Name: colmap_pointmvsnet

Files: *
Copyright: 2026, the colmap_pointmvsnet authors
License: BSD-3-Clause
Comment: The default weights (share/colmap_pointmvsnet/weights/point_mvsnet.weights) were trained on rendered
 scenes only and are under this licence too. The optional weights in weights/research_only/ carry batch-norm
 statistics of a research-only data set: see the README.md beside them.

License: BSD-3-Clause
 ${MVS_LICENSE_TEXT}
")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/copyright DESTINATION share/doc/colmap-pointmvsnet)
install(DIRECTORY docs/ DESTINATION share/doc/colmap-pointmvsnet/docs)

set(CPACK_PACKAGE_NAME colmap-pointmvsnet)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_RESOURCE_FILE_LICENSE ${CMAKE_CURRENT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGE_CONTACT "colmap_pointmvsnet maintainers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "learned dense stereo (Point-MVSNet) for COLMAP workspaces, on any CPU")
set(CPACK_DEBIAN_PACKAGE_DEPENDS "colmap, libopenblas0-pthread")  # the shared libraries: shlibdeps
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
