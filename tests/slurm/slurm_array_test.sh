#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The sharded stereo on a real Slurm cluster against a one-process run (CTest: label slurm).
#
# A rendered 12-view scene through COLMAP's SfM (scripts/sparse_from_known_poses.sh) gives a dense workspace,
# copied twice:
#   one/      colmap_pointmvsnet patch_match_stereo, one process (run beside the array, not through Slurm)
#   sharded/  sbatch --wait --array=0-3 scripts/slurm/patch_match_stereo_array.sbatch (task i: --shard i/4)
# then `colmap stereo_fusion` on both. Checked: every view of patch-match.cfg has its photometric and
# geometric depth and normal maps (and confidence map) in sharded/, byte-identical to one/; fusion.cfg lists
# every view in both; the fused point counts are equal (and fused.ply byte-identical). A view missing from the
# sharded result (a shard that did not run, a last shard that filtered only its own views) fails the test,
# naming the shard; MVS_SLURM_TEST_SKIP_SHARD=2 shows it.
# Then the other shipped scripts on the same cluster:
#   resumed/  sharded/ with one shard's maps deleted and no geometric maps:
#             scripts/slurm/submit_workspace.sh --wait (array + fusion job): the same maps and points again
#   scenes/   a Tanks-and-Temples folder of two scenes: scripts/slurm/submit_scenes.sh --wait (one `dense`
#             task per scene): each fused.ply has the one-process point count
# All runs use one thread per task (the network's floats depend on the thread count).
#
# Usage: tests/slurm/slurm_array_test.sh COLMAP_POINTMVSNET
# Environment:
#   MVS_SLURM_DIR  a cluster from tests/slurm/start_local_slurm.sh (the CTest fixture); unset: the test starts
#                  its own and stops it at the end
#   MVS_SLURM_TEST_SKIP_SHARD=k  leave array task k out (the test must then fail: a self-check)
#   MVS_KEEP_TEST_DIR=1  keep the work folder (it is kept anyway when the test fails)
set -uo pipefail

SOURCE_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
SHARDS=4
NUM_VIEWS=12
START=$(date +%s)
failures=0
WORK="" CLUSTER="" OWN_CLUSTER="" ONE_PID=""

say() { echo "[$(($(date +%s) - START)) s] $*"; }
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}
fatal() {
  echo "FATAL: $*"
  finish 1
}

main() {
  [[ $# -eq 2 ]] || { echo "usage: $0 COLMAP_POINTMVSNET COLMAP_POINTMVSNET_RESEARCH" >&2; exit 2; }
  BIN=$(realpath "$1")
  RESEARCH_BIN=$(realpath "$2")  # renders the scene
  [[ -x $BIN ]] || { echo "$BIN: not an executable (build colmap_pointmvsnet first)" >&2; exit 1; }
  export COLMAP_POINTMVSNET=$BIN COLMAP=${COLMAP:-colmap} QT_QPA_PLATFORM=offscreen
  local tool
  for tool in sbatch slurmctld slurmd munged "$COLMAP"; do
    command -v "$tool" > /dev/null ||
      { echo "$tool not found: run scripts/install_dependencies.sh (slurm-wlm, munge, colmap), or leave this test out: ctest -LE slurm" >&2; exit 1; }
  done
  WORK=$(mktemp -d "${TMPDIR:-/tmp}/slurm_array_test.XXXXXX")
  trap 'finish 1' INT TERM

  if [[ -n ${MVS_SLURM_DIR:-} ]]; then
    [[ -f $MVS_SLURM_DIR/env.sh ]] || fatal "MVS_SLURM_DIR=$MVS_SLURM_DIR has no env.sh: start_local_slurm.sh did not run"
    CLUSTER=$MVS_SLURM_DIR
  else
    CLUSTER=$WORK/cluster
    OWN_CLUSTER=$CLUSTER
    bash "$SOURCE_ROOT/tests/slurm/start_local_slurm.sh" "$CLUSTER" || fatal "the local Slurm cluster did not start"
  fi
  # shellcheck disable=SC1091
  source "$CLUSTER/env.sh"
  local node_state
  node_state=$(sinfo --noheader --format=%t 2>&1 | head -1)
  [[ $node_state == idle || $node_state == mix || $node_state == alloc ]] ||
    fatal "the cluster of $CLUSTER does not answer as it should (sinfo: $node_state)"
  say "Slurm: $(sinfo --noheader --format='%P %D node(s) %c CPUs %t' | head -1) ($SLURM_CONF)"

  say "== scene: $NUM_VIEWS rendered views, COLMAP SfM"
  "$RESEARCH_BIN" render_scene --output_path "$WORK/scene" --Scene.kind object_ring --Scene.seed 11 \
    --Scene.num_views "$NUM_VIEWS" --Scene.width 320 --Scene.height 240 > "$WORK/render.log" 2>&1 ||
    { cat "$WORK/render.log"; fatal "render_scene failed"; }
  SIFT_MAX_NUM_FEATURES=2048 bash "$SOURCE_ROOT/scripts/sparse_from_known_poses.sh" "$WORK/scene" "$WORK/dense" \
    > "$WORK/sfm.log" 2>&1 || { cat "$WORK/sfm.log"; fatal "SfM failed"; }
  mapfile -t VIEWS < <(awk 'NF { if (n++ % 2 == 0) print $1 }' "$WORK/dense/stereo/patch-match.cfg")
  (( ${#VIEWS[@]} == NUM_VIEWS )) || fatal "patch-match.cfg lists ${#VIEWS[@]} views, expected $NUM_VIEWS"
  # image_undistorter lists every image in fusion.cfg: removed, so that only what the stereo writes counts.
  rm -f "$WORK/dense/stereo/fusion.cfg"
  cp -a "$WORK/dense" "$WORK/one"
  cp -a "$WORK/dense" "$WORK/sharded"
  mkdir -p "$WORK/logs"

  # The one-process run goes in the background beside the array (the same work, both cores busy).
  say "== one process: patch_match_stereo (in the background, beside the array)"
  local t0
  t0=$(date +%s)
  "$BIN" patch_match_stereo --workspace_path "$WORK/one" --PointMVSNet.num_threads 1 \
    --GeometricFilter.num_threads 1 > "$WORK/logs/one_process.log" 2>&1 &
  ONE_PID=$!

  # The template takes N from the array (0-3); a partial array needs NUM_SHARDS.
  local array="0-$((SHARDS - 1))" num_shards=()
  if [[ -n ${MVS_SLURM_TEST_SKIP_SHARD:-} ]]; then
    array=$(seq 0 $((SHARDS - 1)) | grep -vx "$MVS_SLURM_TEST_SKIP_SHARD" | paste -sd,)
    num_shards=(--export="ALL,NUM_SHARDS=$SHARDS")
    say "   (self-check: array task $MVS_SLURM_TEST_SKIP_SHARD left out, the test must fail)"
  fi
  say "== Slurm: sbatch --wait --array=$array patch_match_stereo_array.sbatch"
  sbatch --wait --array="$array" "${num_shards[@]}" --cpus-per-task=1 --mem=1G \
    --output="$WORK/logs/stereo-%A_%a.out" "$SOURCE_ROOT/scripts/slurm/patch_match_stereo_array.sbatch" \
    "$WORK/sharded" > "$WORK/logs/sbatch.log" 2>&1 || fail "sbatch --wait: an array task failed ($(cat "$WORK/logs/sbatch.log"))"
  say "   $(($(date +%s) - t0)) s: $(cat "$WORK/logs/sbatch.log")"
  wait "$ONE_PID" || { tail -30 "$WORK/logs/one_process.log"; fatal "one-process patch_match_stereo failed"; }
  say "   one process: done after $(($(date +%s) - t0)) s"
  grep -h "patch_match_stereo shard\|Summary:\|Geometric filter deferred\|^Geometric consistency" \
    "$WORK"/logs/stereo-*.out | sed 's/^/   /'
  local task_logs
  task_logs=$(find "$WORK/logs" -name 'stereo-*.out' | wc -l)
  [[ -n ${MVS_SLURM_TEST_SKIP_SHARD:-} ]] || (( task_logs == SHARDS )) ||
    fail "$task_logs array task logs, expected $SHARDS"

  say "== checks: sharded/ against one/"
  local before=$failures
  compare_workspaces "$WORK/one" "$WORK/sharded"
  (( failures == before )) && say "   every view's maps byte-identical, fusion.cfg the same"

  say "== colmap stereo_fusion on both"
  local points_one points_sharded
  points_one=$(fuse "$WORK/one") || fail "stereo_fusion on one/ failed"
  points_sharded=$(fuse "$WORK/sharded") || fail "stereo_fusion on sharded/ failed"
  say "   one process: ${points_one:-?} points, sharded: ${points_sharded:-?} points"
  [[ -n $points_one && $points_one -gt 0 ]] || fail "one-process fusion gave no points"
  [[ $points_one == "$points_sharded" ]] ||
    fail "fused points differ: one process ${points_one:-none}, sharded ${points_sharded:-none}"
  cmp -s "$WORK/one/fused.ply" "$WORK/sharded/fused.ply" || fail "sharded/fused.ply differs from one/fused.ply"

  say "== self-check: the checks notice a shard whose views are missing"
  cp -a "$WORK/sharded" "$WORK/broken"
  local i
  for ((i = 1; i < ${#VIEWS[@]}; i += SHARDS)); do
    rm -f "$WORK/broken/stereo/"{depth,normal}_maps/"${VIEWS[$i]}".{photometric,geometric}.bin
  done
  local saved=$failures
  compare_workspaces "$WORK/one" "$WORK/broken" > "$WORK/logs/self_check.log"
  if (( failures > saved )); then
    failures=$saved
    say "   noticed: $(grep -c '^FAIL' "$WORK/logs/self_check.log") failures, e.g. $(grep -m1 '^FAIL' "$WORK/logs/self_check.log")"
  else
    fail "the checks did not notice shard 1's views missing"
  fi

  say "== submit_workspace.sh --wait: resume after a failed task (shard 2's maps gone, no geometric maps)"
  cp -a "$WORK/sharded" "$WORK/resumed"
  rm -f "$WORK/resumed/fused.ply" "$WORK/resumed/stereo/fusion.cfg" "$WORK/resumed/stereo/"*_maps/*.geometric.bin
  for ((i = 2; i < ${#VIEWS[@]}; i += SHARDS)); do
    rm -f "$WORK/resumed/stereo/"{depth,normal}_maps/"${VIEWS[$i]}".photometric.bin \
      "$WORK/resumed/stereo/confidence_maps/${VIEWS[$i]}.bin"
  done
  t0=$(date +%s)
  STEREO_SBATCH_OPTIONS="--cpus-per-task=1 --mem=1G" FUSION_SBATCH_OPTIONS="--cpus-per-task=1 --mem=1G" \
    LOG_DIR="$WORK/logs/resumed" bash "$SOURCE_ROOT/scripts/slurm/submit_workspace.sh" --wait "$WORK/resumed" \
    "$SHARDS" > "$WORK/logs/submit_workspace.log" 2>&1 ||
    fail "submit_workspace.sh --wait failed: $(tail -5 "$WORK/logs/submit_workspace.log")"
  sed 's/^/   /' "$WORK/logs/submit_workspace.log"
  say "   $(($(date +%s) - t0)) s; recomputed: $(grep -h 'views done' "$WORK"/logs/resumed/pmvsnet-stereo-*.out | paste -sd'|')"
  compare_workspaces "$WORK/one" "$WORK/resumed"
  local points_resumed
  points_resumed=$(ply_points "$WORK/resumed/fused.ply")
  say "   fusion job: ${points_resumed:-no fused.ply} points"
  [[ $points_resumed == "$points_one" ]] || fail "resumed workspace: ${points_resumed:-no} fused points, one process $points_one"
  cmp -s "$WORK/one/fused.ply" "$WORK/resumed/fused.ply" 2> /dev/null || fail "resumed/fused.ply differs from one/fused.ply"

  say "== submit_workspace.sh --wait: an array larger than the workspace ($((${#VIEWS[@]} + 2)) tasks, ${#VIEWS[@]} views)"
  cp -a "$WORK/sharded" "$WORK/oversized"
  rm -f "$WORK/oversized/fused.ply" "$WORK/oversized/stereo/fusion.cfg" "$WORK/oversized/stereo/"*_maps/*.geometric.bin
  STEREO_SBATCH_OPTIONS="--cpus-per-task=1 --mem=1G" FUSION_SBATCH_OPTIONS="--cpus-per-task=1 --mem=1G" \
    LOG_DIR="$WORK/logs/oversized" bash "$SOURCE_ROOT/scripts/slurm/submit_workspace.sh" --wait "$WORK/oversized" \
    "$((${#VIEWS[@]} + 2))" > "$WORK/logs/submit_oversized.log" 2>&1 ||
    fail "submit_workspace.sh --wait with more tasks than views failed: $(tail -5 "$WORK/logs/submit_oversized.log")"
  local empty_tasks
  empty_tasks=$(grep -l "has no views" "$WORK"/logs/oversized/pmvsnet-stereo-*.out 2> /dev/null | wc -l)
  say "   $empty_tasks tasks said they had no views"
  [[ $empty_tasks == 2 ]] || fail "$empty_tasks array tasks said they had no views, expected 2"
  cmp -s "$WORK/one/fused.ply" "$WORK/oversized/fused.ply" 2> /dev/null ||
    fail "oversized/fused.ply is missing or differs from one/fused.ply"

  say "== submit_scenes.sh --wait: a folder of two scenes, one dense task each"
  mkdir -p "$WORK/scenes/not_a_scene"
  cp -a "$WORK/one" "$WORK/scenes/sceneA"
  cp -a "$WORK/sharded" "$WORK/scenes/sceneB"
  rm -f "$WORK/scenes/"scene?/fused.ply
  t0=$(date +%s)
  SCENES_SBATCH_OPTIONS="--cpus-per-task=1 --mem=1G" LOG_DIR="$WORK/logs/scenes" \
    bash "$SOURCE_ROOT/scripts/slurm/submit_scenes.sh" --wait "$WORK/scenes" > "$WORK/logs/submit_scenes.log" 2>&1 ||
    fail "submit_scenes.sh --wait failed: $(tail -5 "$WORK/logs/submit_scenes.log")"
  sed 's/^/   /' "$WORK/logs/submit_scenes.log"
  say "   $(($(date +%s) - t0)) s"
  local scene points
  for scene in sceneA sceneB; do
    points=$(ply_points "$WORK/scenes/$scene/fused.ply")
    [[ $points == "$points_one" ]] || fail "scenes/$scene: ${points:-no} fused points, one process $points_one"
    cmp -s "$WORK/one/fused.ply" "$WORK/scenes/$scene/fused.ply" || fail "scenes/$scene/fused.ply differs from one/fused.ply"
  done
  [[ $(grep -c "^scene[AB] " "$WORK/logs/scenes/summary.txt" 2> /dev/null) == 2 ]] ||
    fail "summary.txt does not list the two scenes"
  grep -q not_a_scene "$WORK/logs/scenes/summary.txt" 2> /dev/null && fail "summary.txt lists a folder without sparse/"

  finish 0
}

# Every view of patch-match.cfg has its maps in $2, byte-identical to $1; fusion.cfg lists every view in both.
compare_workspaces() {
  local reference=$1 candidate=$2 i view file missing=() differ=() unstereo=() no_geometric=0
  for ((i = 0; i < SHARDS; ++i)); do unstereo[i]=0; done
  for ((i = 0; i < ${#VIEWS[@]}; ++i)); do
    view=${VIEWS[$i]}
    local photometric_missing=0 geometric_missing=0
    for file in depth_maps/$view.photometric.bin normal_maps/$view.photometric.bin confidence_maps/$view.bin \
      depth_maps/$view.geometric.bin normal_maps/$view.geometric.bin; do
      [[ -f $reference/stereo/$file ]] || fail "one-process run has no $file"
      if [[ ! -f $candidate/stereo/$file ]]; then
        missing+=("$file (shard $((i % SHARDS)))")
        if [[ $file == *.geometric.bin ]]; then geometric_missing=1; else photometric_missing=1; fi
      elif ! cmp -s "$reference/stereo/$file" "$candidate/stereo/$file"; then
        differ+=("$file")
      fi
    done
    unstereo[i % SHARDS]=$((unstereo[i % SHARDS] + photometric_missing))
    no_geometric=$((no_geometric + geometric_missing))
  done
  if (( ${#missing[@]} )); then
    local summary=""
    for ((i = 0; i < SHARDS; ++i)); do
      (( unstereo[i] == 0 )) || summary+=" shard $i: ${unstereo[i]} views without stereo maps;"
    done
    (( no_geometric == 0 )) || summary+=" $no_geometric of ${#VIEWS[@]} views without geometric maps (no run filtered every view);"
    fail "$(basename "$candidate"):${summary%;}"
    fail "$(basename "$candidate"): ${#missing[@]} maps missing: ${missing[*]}"
  fi
  (( ${#differ[@]} == 0 )) ||
    fail "$(basename "$candidate"): ${#differ[@]} maps differ from the one-process run: ${differ[*]}"
  local expected listed_reference listed
  expected=$(printf '%s\n' "${VIEWS[@]}" | LC_ALL=C sort)
  listed_reference=$(awk NF "$reference/stereo/fusion.cfg" 2> /dev/null | LC_ALL=C sort)
  listed=$(awk NF "$candidate/stereo/fusion.cfg" 2> /dev/null | LC_ALL=C sort)
  [[ $listed_reference == "$expected" ]] || fail "one-process fusion.cfg does not list every view"
  [[ $listed == "$expected" ]] ||
    fail "$(basename "$candidate")/stereo/fusion.cfg lists $(wc -w <<< "$listed") of ${#VIEWS[@]} views;" \
      "missing: $(comm -23 <(echo "$expected") <(echo "$listed") | paste -sd' ')"
}

# colmap stereo_fusion of a workspace's geometric maps (as fusion.cfg lists them); prints the point count.
fuse() {
  "$COLMAP" stereo_fusion --workspace_path "$1" --workspace_format COLMAP --input_type geometric \
    --output_path "$1/fused.ply" --StereoFusion.min_num_pixels 3 --StereoFusion.num_threads 1 \
    > "$1/stereo_fusion.log" 2>&1 || { tail -20 "$1/stereo_fusion.log" >&2; return 1; }
  ply_points "$1/fused.ply"
}

ply_points() { awk '/^element vertex/ { print $3; exit } /^end_header/ { exit }' "$1" 2> /dev/null; }

finish() {
  local status=$1
  if [[ -n $ONE_PID ]] && kill -0 "$ONE_PID" 2> /dev/null; then kill "$ONE_PID"; fi
  (( failures == 0 )) || status=1
  if (( status != 0 )); then
    echo "---- Slurm logs ($CLUSTER/log)"
    tail -n 15 "$CLUSTER"/log/*.log 2> /dev/null
    echo "---- job logs"
    tail -n 20 "$WORK"/logs/stereo-*.out 2> /dev/null
  fi
  [[ -n $OWN_CLUSTER ]] && bash "$SOURCE_ROOT/tests/slurm/stop_local_slurm.sh" "$OWN_CLUSTER" > /dev/null
  if (( status == 0 )) && [[ -z ${MVS_KEEP_TEST_DIR:-} ]]; then
    rm -rf "$WORK"
  else
    echo "work folder kept: $WORK"
  fi
  say "$( ((status == 0)) && echo PASSED || echo "FAILED ($failures failed checks)")"
  exit "$status"
}

main "$@"
