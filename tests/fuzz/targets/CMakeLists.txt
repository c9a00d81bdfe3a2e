# SPDX-License-Identifier: BSD-3-Clause
# The libFuzzer targets of the binary readers, a project of its own so that clang builds it with sanitizers
# beside the main (gcc) build; tests/fuzz/run_fuzzers.sh configures it into build/fuzz. See docs/testing.md.
cmake_minimum_required(VERSION 3.20)
project(colmap_pointmvsnet_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(tests/fuzz/run_fuzzers.sh does)")
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # colmap_plugin/formats/file_digest.cc
find_package(Boost REQUIRED COMPONENTS program_options)  # project files (.ini)

get_filename_component(MVS_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)
include(${MVS_ROOT}/tests/fuzz/targets.cmake)

# Every sanitizer report is fatal, so that libFuzzer stops at the first one and saves the input.
set(MVS_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_compile_options(-O1 -g)

# The readers, coverage-instrumented: the sources of mvs_colmap_formats (colmap_plugin/formats/*.cc, which need only
# Eigen and OpenSSL), the torch-free half of the weights file, and the project (.ini) file reader (Boost).
file(GLOB MVS_FORMATS_SOURCES CONFIGURE_DEPENDS ${MVS_ROOT}/colmap_plugin/formats/*.cc)
list(FILTER MVS_FORMATS_SOURCES EXCLUDE REGEX "_test\\.cc$")
add_library(mvs_fuzz_readers STATIC ${MVS_FORMATS_SOURCES} ${MVS_ROOT}/pointmvsnet/network_config.cc
                                    ${MVS_ROOT}/pointmvsnet/weights_file_format.cc
                                    ${MVS_ROOT}/colmap_plugin/commands/project_file.cc
                                    ${MVS_ROOT}/colmap_plugin/commands/option_hints.cc)
target_include_directories(mvs_fuzz_readers PUBLIC ${MVS_ROOT})
target_link_libraries(mvs_fuzz_readers PUBLIC Eigen3::Eigen OpenSSL::Crypto Boost::program_options)
target_compile_options(mvs_fuzz_readers PUBLIC ${MVS_SANITIZERS} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(mvs_fuzz_readers PUBLIC ${MVS_SANITIZERS})

foreach(target ${MVS_FUZZ_TARGETS})
  add_executable(fuzz_${target} ${target}_fuzzer.cc)
  target_link_libraries(fuzz_${target} PRIVATE mvs_fuzz_readers)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# Regenerates the valid and invalid seeds of tests/fuzz/corpus (run_fuzzers.sh --make-seeds); not built by default.
add_executable(make_seed_corpus EXCLUDE_FROM_ALL make_seed_corpus.cc)
target_link_libraries(make_seed_corpus PRIVATE mvs_fuzz_readers)
