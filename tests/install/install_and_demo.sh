#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Installs the build into a temporary prefix, runs the demo from there (the binary must find its shipped
# weights in the prefix, not in the source tree), and packs the Debian package of the same tree.
# Usage: tests/install/install_and_demo.sh BUILD_DIR
set -euo pipefail
BUILD=$(realpath "$1")
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
PREFIX=$WORK/prefix
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$BUILD" --prefix "$PREFIX" > "$WORK/install.log"
[[ -x $PREFIX/bin/colmap_pointmvsnet ]] || fail "no bin/colmap_pointmvsnet in the prefix"
[[ -x $PREFIX/bin/colmap_pointmvsnet_research ]] || fail "no bin/colmap_pointmvsnet_research (the demo renders its scene with it)"
[[ -f $PREFIX/share/colmap_pointmvsnet/weights/point_mvsnet.weights ]] || fail "no weights in the prefix"
[[ -f $PREFIX/share/colmap_pointmvsnet/weights/research_only/point_mvsnet.weights ]] ||
  fail "no research-only weights in the prefix"
# The help of an installed binary names no path of the machine it was built on.
"$PREFIX/bin/colmap_pointmvsnet" patch_match_stereo --help > "$WORK/help.txt"
! grep -q "$(dirname "$BUILD")" "$WORK/help.txt" || fail "--help names the build machine's source tree"

# --version names the installed weights with the hash sha256sum gives, and the COLMAP it runs.
"$PREFIX/bin/colmap_pointmvsnet" --version > "$WORK/version.txt"
WEIGHTS=$PREFIX/share/colmap_pointmvsnet/weights/point_mvsnet.weights
grep -qx "weights: $WEIGHTS sha256 $(sha256sum "$WEIGHTS" | cut -d' ' -f1)" "$WORK/version.txt" &&
  grep -q "^COLMAP: COLMAP 3" "$WORK/version.txt" || { cat "$WORK/version.txt"; fail "--version"; }

# The demo from the prefix, in a folder outside the source tree.
cd "$WORK"
bash "$PREFIX/share/colmap_pointmvsnet/scripts/demo.sh" "$WORK/demo" > "$WORK/demo.log" 2>&1 ||
  { tail -30 "$WORK/demo.log"; fail "the installed demo failed"; }
# The shipped weights, adapted to the demo's views (the statistics pass names its base).
grep -q "statistics of $PREFIX/share/colmap_pointmvsnet/weights/point_mvsnet.weights " "$WORK/demo.log" ||
  { grep -E "Network:|statistics of" "$WORK/demo.log"; fail "the installed binary did not use the prefix's weights"; }
LAST=$(tail -1 "$WORK/demo.log")
echo "$LAST"
F=$(sed -n 's/^Seen-surface F-score: \([0-9.]*\) %.*/\1/p' <<< "$LAST")
[[ -n $F ]] || fail "the demo's last line is not the seen-surface score: $LAST"
# Measured 78.1 % with the shipped weights (SfM is not bit-repeatable: a margin); far lower means a break.
awk -v f="$F" 'BEGIN { exit !(f > 60) }' || fail "seen-surface F-score $F % <= 60 %"

# The Debian package holds the same tree under /usr.
(cd "$BUILD" && cpack -G DEB -B "$WORK/package" > "$WORK/cpack.log" 2>&1) || { tail -20 "$WORK/cpack.log"; fail "cpack"; }
DEB=$(ls "$WORK"/package/*.deb)
dpkg-deb -c "$DEB" > "$WORK/package.txt"
grep -q "./usr/bin/colmap_pointmvsnet" "$WORK/package.txt" || fail "the package has no /usr/bin/colmap_pointmvsnet"
grep -q "./usr/bin/colmap_pointmvsnet_research" "$WORK/package.txt" || fail "the package has no /usr/bin/colmap_pointmvsnet_research"
grep -q "./usr/share/colmap_pointmvsnet/weights/point_mvsnet.weights" "$WORK/package.txt" || fail "no weights in the package"
grep -q "./usr/share/colmap_pointmvsnet/weights/research_only/point_mvsnet.weights" "$WORK/package.txt" ||
  fail "no research-only weights in the package"
dpkg-deb --fsys-tarfile "$DEB" | tar -xO ./usr/share/doc/colmap-pointmvsnet/copyright > "$WORK/copyright" ||
  fail "the package has no /usr/share/doc/colmap-pointmvsnet/copyright"
grep -q "^License: BSD-3-Clause" "$WORK/copyright" && grep -q "Redistribution and use in source and binary" "$WORK/copyright" ||
  fail "the package's copyright file does not carry the BSD-3-Clause licence"
echo "Package: $(basename "$DEB"), depends: $(dpkg-deb -f "$DEB" Depends)"
echo "PASS"
