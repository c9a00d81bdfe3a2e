# SPDX-License-Identifier: BSD-3-Clause
# The fuzz targets of the binary readers (docs/testing.md), as CTest tests labelled "fuzz": fuzz_build configures
# and builds the clang project tests/fuzz/targets into build/fuzz (a fixture, so that the targets build once),
# then each fuzz_<target> runs its target over tests/fuzz/corpus/<target> for MVS_FUZZ_SECONDS and fails on any
# crash, sanitizer report, leak, huge allocation or hang.
include(${CMAKE_CURRENT_SOURCE_DIR}/targets.cmake)
set(MVS_FUZZ_SECONDS 15 CACHE STRING "seconds each fuzz target runs in ctest")
set(fuzz_script ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzers.sh)
set(fuzz_build_dir ${CMAKE_BINARY_DIR}/fuzz)

add_test(NAME fuzz_build COMMAND bash ${fuzz_script} --build-only --build-dir ${fuzz_build_dir})
set_tests_properties(fuzz_build PROPERTIES FIXTURES_SETUP mvs_fuzz_build LABELS fuzz TIMEOUT 600)
foreach(target ${MVS_FUZZ_TARGETS})
  add_test(NAME fuzz_${target}
           COMMAND bash ${fuzz_script} --build-dir ${fuzz_build_dir} --seconds ${MVS_FUZZ_SECONDS} ${target})
  math(EXPR timeout "${MVS_FUZZ_SECONDS} + 120")
  set_tests_properties(fuzz_${target} PROPERTIES FIXTURES_REQUIRED mvs_fuzz_build LABELS fuzz TIMEOUT ${timeout})
endforeach()
