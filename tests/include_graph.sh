#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The include graph of the product's libraries points only downwards (docs/architecture.md, "Folders in data-flow
# order"): formats <- view_selection <- fusion_bridge, evaluation <- pointmvsnet (network, methods, training) <-
# stereo <- commands. Each folder's non-test sources may include project headers of the folders listed for it, and
# no others; LibTorch headers stay inside pointmvsnet/; no product source includes a test helper (a testing/
# folder); the per-view pipeline (colmap_plugin/stereo), the methods, the network and the libraries below them
# include none of the research tools (the renderer of synthetic scenes, the network evaluation, the benchmarks), and
# neither do the product's commands: the research tools' commands are a second executable
# (pointmvsnet/research/commands/, colmap_pointmvsnet_research).
# Usage: tests/include_graph.sh SOURCE_DIR
#        tests/include_graph.sh --self-check   (plants one violation of each rule in a scratch tree: each must fail)
set -euo pipefail
if [[ "$1" == --self-check ]]; then
  scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' EXIT
  plant() {  # plant FILE LINE EXPECTED: a tree of 101 clean files and FILE holding LINE must fail with EXPECTED
    rm -rf "$scratch/tree" && mkdir -p "$scratch/tree/colmap_plugin/formats"
    for k in $(seq 101); do echo '#include "colmap_plugin/formats/a.h"' > "$scratch/tree/colmap_plugin/formats/f$k.cc"; done
    mkdir -p "$scratch/tree/$(dirname "$1")" && echo "$2" > "$scratch/tree/$1"
    git -C "$scratch/tree" init -q && git -C "$scratch/tree" add -A
    if output=$(bash "$0" "$scratch/tree" 2>&1); then echo "FAIL: self-check: $1 with '$2' passed" >&2; exit 1; fi
    grep -qF "$3" <<< "$output" || { echo "FAIL: self-check: expected '$3' in: $output" >&2; exit 1; }
  }
  plant colmap_plugin/formats/up.cc '#include "fusion_bridge/normals.h"' "may include only colmap_plugin/formats"
  plant fusion_bridge/torch.cc '#include <torch/torch.h>' "includes LibTorch outside pointmvsnet/"
  plant pointmvsnet/methods/m.cc '#include "pointmvsnet/research/plane_scene.h"' "includes the research tool"
  plant colmap_plugin/commands/c.cc '#include "pointmvsnet/research/real_scene_export.h"' "includes the research tool"
  plant view_selection/v.cc '#include "view_selection/testing/x.h"' "includes the test helper"
  echo "PASS: self-check: each planted violation fails"
  exit 0
fi
cd "$1"
fail_count=0
fail() { echo "FAIL: $*" >&2; fail_count=$((fail_count + 1)); }

# folder -> the folders its headers may come from (itself included). Subfolders listed separately are excluded
# from their parent's files.
declare -A allowed=(
  [colmap_plugin/formats]="colmap_plugin/formats"
  [view_selection]="colmap_plugin/formats view_selection"
  [fusion_bridge]="colmap_plugin/formats view_selection fusion_bridge"
  [evaluation]="colmap_plugin/formats view_selection evaluation"
  [pointmvsnet/synthetic]="colmap_plugin/formats pointmvsnet/synthetic"
  [pointmvsnet]="colmap_plugin/formats pointmvsnet pointmvsnet/network"
  [pointmvsnet/network]="pointmvsnet pointmvsnet/network"
  [pointmvsnet/methods]="colmap_plugin/formats view_selection pointmvsnet pointmvsnet/methods"
  [colmap_plugin/stereo]="colmap_plugin/formats view_selection fusion_bridge pointmvsnet pointmvsnet/methods
                          pointmvsnet/training colmap_plugin/stereo"
  [pointmvsnet/research]="colmap_plugin/formats view_selection fusion_bridge evaluation pointmvsnet pointmvsnet/network
                          pointmvsnet/methods pointmvsnet/synthetic pointmvsnet/training pointmvsnet/research"
  [pointmvsnet/training]="colmap_plugin/formats view_selection fusion_bridge evaluation pointmvsnet
                          pointmvsnet/network pointmvsnet/methods pointmvsnet/synthetic pointmvsnet/training"
  [pointmvsnet/research/commands]="colmap_plugin/formats view_selection fusion_bridge evaluation pointmvsnet
                          pointmvsnet/methods pointmvsnet/synthetic pointmvsnet/training pointmvsnet/research
                          colmap_plugin/stereo colmap_plugin/commands pointmvsnet/research/commands"
)

# The research tools' headers, and the product files that must not include them.
research='^(pointmvsnet/research/|pointmvsnet/synthetic/|pointmvsnet/training/network_evaluation\.|pointmvsnet/compute_peak\.)'
product_without_research='^(colmap_plugin/formats|view_selection|fusion_bridge|pointmvsnet/network|pointmvsnet/methods)/|^pointmvsnet/[^/]*$|^colmap_plugin/stereo/|^colmap_plugin/commands/'

is_product_source() {  # not a test, not a test helper
  [[ "$1" != *_test.cc && "$1" != */testing/* ]]
}

checked=0
while IFS= read -r file; do
  is_product_source "$file" || continue
  checked=$((checked + 1))
  folder=$(dirname "$file")
  while IFS= read -r header; do
    [[ -n "$header" ]] || continue
    header_folder=$(dirname "$header")
    if [[ "$header" == */testing/* ]]; then
      fail "$file includes the test helper $header"
    fi
    if [[ -n "${allowed[$folder]+set}" ]]; then
      ok=0
      for permitted in ${allowed[$folder]}; do [[ "$header_folder" == "$permitted" ]] && ok=1; done
      ((ok)) || fail "$file ($folder) includes $header: $folder may include only ${allowed[$folder]//$'\n'/ }"
    fi
    if [[ "$file" =~ $product_without_research && ! "$file" =~ $research && "$header" =~ $research ]]; then
      fail "$file, a product source, includes the research tool $header"
    fi
  done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$file")
  if [[ "$file" != pointmvsnet/* ]] && grep -qE '^#include <(torch|ATen|c10)/' "$file"; then
    fail "$file includes LibTorch outside pointmvsnet/"
  fi
done < <(git ls-files 'colmap_plugin/*.cc' 'colmap_plugin/*.h' 'view_selection/*.cc' 'view_selection/*.h' \
           'fusion_bridge/*.cc' 'fusion_bridge/*.h' 'evaluation/*.cc' 'evaluation/*.h' 'pointmvsnet/*.cc' 'pointmvsnet/*.h')

(( checked > 100 )) || { echo "FAIL: only $checked product sources found under $1" >&2; exit 1; }
(( fail_count == 0 )) || { echo "FAIL: $fail_count include(s) against the layers" >&2; exit 1; }
echo "PASS: the $checked product sources include only the layers below them; LibTorch stays in pointmvsnet/"
