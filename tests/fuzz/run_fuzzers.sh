#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Builds the libFuzzer targets of the binary readers (tests/fuzz/targets, with clang) and runs each over its
# committed corpus (tests/fuzz/corpus/<target>) for a fixed time; fails on any crash, sanitizer report, leak,
# huge allocation or hang. The CTest tests labelled "fuzz" call it (tests/fuzz/CMakeLists.txt); docs/testing.md.
#
#   bash tests/fuzz/run_fuzzers.sh [options] [target ...] [-- libFuzzer flags]     (no target: every target)
#     --seconds N      fuzzing time per target (default: $MVS_FUZZ_SECONDS, else 15)
#     --build-dir DIR  the clang build (default: $MVS_FUZZ_BUILD_DIR, else build/fuzz)
#     --build-only     configure and build, run nothing
#     --make-seeds     rewrite the generated seeds (valid-*, invalid-*) of tests/fuzz/corpus and check them
# e.g. bash tests/fuzz/run_fuzzers.sh --seconds 600 ply -- -jobs=2 -workers=2
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
seconds="${MVS_FUZZ_SECONDS:-15}"
build_dir="${MVS_FUZZ_BUILD_DIR:-$root/build/fuzz}"
build_only=0
make_seeds=0
targets=()
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --build-only) build_only=1; shift ;;
    --make-seeds) make_seeds=1; shift ;;
    --) shift; extra=("$@"); break ;;
    -*) echo "run_fuzzers.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
mkdir -p "$build_dir"
build_dir="$(cd "$build_dir" && pwd)"

# Configure and build under a lock: the CTest tests may start this script several times at once.
(
  flock 9
  if ! command -v clang++ > /dev/null; then
    echo "run_fuzzers.sh: clang++ not found (bash scripts/install_dependencies.sh installs clang and libFuzzer)" >&2
    exit 1
  fi
  if [ ! -f "$build_dir/CMakeCache.txt" ]; then
    cmake -S "$root/tests/fuzz/targets" -B "$build_dir" -G Ninja -DCMAKE_CXX_COMPILER=clang++ \
      > "$build_dir/configure.log" 2>&1 || { cat "$build_dir/configure.log"; exit 1; }
  fi
  build_targets=()
  [ "$make_seeds" -eq 1 ] && build_targets=(--target make_seed_corpus)
  cmake --build "$build_dir" "${build_targets[@]}" > "$build_dir/build.log" 2>&1 || {
    cat "$build_dir/build.log"
    echo "run_fuzzers.sh: the fuzz build failed (libFuzzer is in libclang-rt-14-dev: bash scripts/install_dependencies.sh)" >&2
    exit 1
  }
) 9> "$build_dir/.lock"

if [ "$make_seeds" -eq 1 ]; then
  "$build_dir/make_seed_corpus" "$root/tests/fuzz/corpus"
  echo "Seeds written to tests/fuzz/corpus and checked."
  exit 0
fi
[ "$build_only" -eq 1 ] && exit 0

if [ ${#targets[@]} -eq 0 ]; then
  for corpus in "$root"/tests/fuzz/corpus/*/; do targets+=("$(basename "$corpus")"); done
fi
cd "$build_dir"  # libFuzzer's own files (fuzz-<job>.log with -jobs) land here, not in the checkout
status=0
for target in "${targets[@]}"; do
  binary="$build_dir/fuzz_$target"
  corpus="$root/tests/fuzz/corpus/$target"
  [ -x "$binary" ] && [ -d "$corpus" ] || { echo "run_fuzzers.sh: no fuzz target '$target'" >&2; exit 2; }
  # New inputs go to the first folder (the build's), never into the committed corpus.
  work="$build_dir/work/$target"
  artifacts="$build_dir/artifacts/$target"
  mkdir -p "$work" "$artifacts"
  log="$build_dir/$target.log"
  echo "== fuzz_$target: ${seconds} s over tests/fuzz/corpus/$target ($(ls "$corpus" | wc -l) seeds)"
  if "$binary" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 \
       -print_final_stats=1 -artifact_prefix="$artifacts/" "${extra[@]}" "$work" "$corpus" > "$log" 2>&1; then
    echo "   $(grep -E "^Done [0-9]+ runs" "$log" | tail -1), $(grep -oE "cov: [0-9]+ ft: [0-9]+ corp: [0-9]+" "$log" | tail -1)"
  else
    status=1
    cat "$log"
    echo "FAILED: fuzz_$target. The input is in $artifacts/ (reproduce: $binary <file>)."
    echo "Fix the reader, then add the input as tests/fuzz/corpus/$target/crash-<what>, with a unit test."
  fi
done
exit $status
