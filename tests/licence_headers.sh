#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The licence is in the tree and in every source file: LICENSE is the 3-clause BSD licence, and each C++,
# CMake and shell file of the source folders names it in an SPDX line near its top.
# Usage: tests/licence_headers.sh SOURCE_DIR
set -euo pipefail
cd "$1"
fail() { echo "FAIL: $*" >&2; exit 1; }
[[ -f LICENSE ]] || fail "no LICENSE file in $1"
grep -q "^BSD 3-Clause License" LICENSE && grep -q "Neither the name of the copyright holder" LICENSE ||
  fail "LICENSE is not the BSD 3-Clause licence"
checked=0
missing=()
while IFS= read -r -d '' file; do
  checked=$((checked + 1))
  head -3 "$file" | grep -q "SPDX-License-Identifier: BSD-3-Clause" || missing+=("$file")
done < <(find CMakeLists.txt .ci colmap_plugin pointmvsnet view_selection fusion_bridge evaluation tests scripts weights \
           -path tests/fuzz/corpus -prune -o -type f \
           \( -name '*.cc' -o -name '*.h' -o -name '*.sh' -o -name '*.sbatch' -o -name CMakeLists.txt \
              -o -name '*.cmake' -o -path .ci/run \) -print0 2>/dev/null)
(( checked > 100 )) || fail "only $checked source files found under $1"
(( ${#missing[@]} == 0 )) || fail "${#missing[@]} files without an SPDX line in their first 3 lines: ${missing[*]}"
echo "PASS: LICENSE is BSD-3-Clause; $checked source files carry its SPDX line"
