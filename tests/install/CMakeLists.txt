# SPDX-License-Identifier: BSD-3-Clause
# `cmake --install` into a temporary prefix, the demo run from there, and `cpack -G DEB` of the same tree.
add_test(NAME install_and_demo COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_demo.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_and_demo PROPERTIES LABELS e2e TIMEOUT 900)
