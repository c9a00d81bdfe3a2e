#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Every C++ source is in the project's one format (.clang-format at the root): `clang-format -i FILE` mends one.
# Usage: tests/format_check.sh SOURCE_DIR
set -euo pipefail
cd "$1"
command -v clang-format > /dev/null || { echo "FAIL: clang-format not found (scripts/install_dependencies.sh)" >&2; exit 1; }
[[ -f .clang-format ]] || { echo "FAIL: no .clang-format in $1" >&2; exit 1; }
mapfile -t files < <(git ls-files '*.cc' '*.h')
(( ${#files[@]} > 100 )) || { echo "FAIL: only ${#files[@]} sources found under $1" >&2; exit 1; }
unformatted=()
for file in "${files[@]}"; do
  clang-format --dry-run --Werror "$file" > /dev/null 2>&1 || unformatted+=("$file")
done
(( ${#unformatted[@]} == 0 )) ||
  { echo "FAIL: ${#unformatted[@]} files differ from .clang-format (clang-format -i mends them): ${unformatted[*]}" >&2; exit 1; }
echo "PASS: the ${#files[@]} C++ sources are in the format of .clang-format"
