#!/usr/bin/env bash
# Runs every libFuzzer target (or the ones named) in the clang sanitizer build (build-sanitize,
# made here if missing), as many at a time as there are cores. docs/fuzzing.md.
#
#   bash scripts/fuzz.sh [TARGET...]                  repeatable (CI): a fixed -seed and -runs count
#   bash scripts/fuzz.sh --explore [SECONDS] [TARGET...]   fresh mutations for SECONDS each (default 300)
#
# The repeatable run starts from the committed inputs alone (fuzz/seeds, fuzz/regressions and,
# by path, the shared assets) in a folder emptied first, with LIGHTWARP_FUZZ_SEED (default 1) and
# the executions per target below: two runs of one commit fuzz the same inputs, and a red one
# replays. --explore draws a fresh seed, keeps what it discovers in
# build-sanitize/fuzz/corpus/<target> for the next exploration, and copies every input that
# fails into fuzz/regressions/<target>/, where test_fuzz_inputs replays it from then on.
# A crash, hang (over 10 s exploring, 300 s repeatable) or out-of-memory (over 2 GiB) makes the
# script fail.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=repeatable
seconds=300
if [ "${1:-}" = --explore ]; then
  mode=explore
  shift
  if [[ "${1:-}" =~ ^[0-9]+$ ]]; then seconds="$1"; shift; fi
fi
all_targets=(gltf_memory gltf_files environment_map graph_json set_param shader_includes mesh_ply mesh_obj mesh_stl)
targets=("${@:-${all_targets[@]}}")
seed="${LIGHTWARP_FUZZ_SEED:-1}"
build=build-sanitize
assets=../shared/assets

# Executions per target in the repeatable run, about 30 s each on the CI machine (the
# environment_map target is slow under AddressSanitizer: OpenImageIO's buffers).
declare -A repeatable_runs=(
  [gltf_memory]=5000 [gltf_files]=50000 [environment_map]=2000 [graph_json]=200000 [set_param]=16000 [shader_includes]=16000
  [mesh_ply]=400000 [mesh_obj]=330000 [mesh_stl]=800000
)

bash scripts/sanitize.sh --configure
ninja -C "$build" "${targets[@]/#/fuzz_}"

# Shared assets are linked, not copied, into a seed folder per target.
declare -A asset_seeds=(
  [gltf_memory]="models/teapot.glb models/suzanne.gltf"
  [environment_map]="env/grace_latlong_256.hdr env/courtyard.exr"
)
work="$build/fuzz"
for target in "${targets[@]}"; do
  mkdir -p "$work/corpus/$target" "$work/artifacts/$target" "$work/assets/$target" fuzz/regressions/"$target"
  rm -rf "$work/repeatable/$target" "$work/artifacts/$target"/*
  mkdir -p "$work/repeatable/$target"
  for asset in ${asset_seeds[$target]:-}; do
    [ -f "$assets/$asset" ] && ln -sf "$(realpath "$assets/$asset")" "$work/assets/$target/"
  done
done

run_target() {
  local target="$1" mode="$2" seconds="$3" seed="$4" runs="$5" work="$6" build="$7"
  local log="$work/$target.log" budget corpus launcher=()
  if [ "$mode" = explore ]; then
    budget=(-max_total_time="$seconds" -seed=0 -timeout=10)
    corpus="$work/corpus/$target"
  else
    # No corpus reloads, no per-input leak check (LeakSanitizer stops the world with a thread
    # of its own), no mutations from compared values (they include heap addresses) and a hang
    # limit whose alarm (every half of it) never fires in a run: each made what is found depend
    # on timing or memory layout. Exploring keeps all of them.
    budget=(-runs="$runs" -seed="$seed" -reload=0 -detect_leaks=0 -use_cmp=0 -timeout=300)
    corpus="$work/repeatable/$target"
    # The same paths and addresses in every run, wherever the checkout is: they reach error
    # messages, hashes and orderings, and so what the fuzzer sees as new coverage.
    export LIGHTWARP_FUZZ_SCRATCH="/tmp/lightwarp-fuzz-scratch/$target"
    # One decoding thread in OpenImageIO and OpenEXR, and no timed release of freed memory.
    export OPENIMAGEIO_THREADS=1 ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}allocator_release_to_os_interval_ms=-1"
    launcher=(setarch "$(uname -m)" --addr-no-randomize)
  fi
  # stderr closed (-close_fd_mask=2): the loaders' notes would flood the log; libFuzzer
  # and the sanitizers keep reporting on a copy of it.
  if "${launcher[@]}" "$build/bin/fuzz_$target" "${budget[@]}" -rss_limit_mb=2048 -print_final_stats=1 \
    -close_fd_mask=2 -artifact_prefix="$work/artifacts/$target/" \
    "$corpus" "fuzz/seeds/$target" "fuzz/regressions/$target" "$work/assets/$target" >"$log" 2>&1; then
    result=ok
  else
    result="FAILED (log $log, input in $work/artifacts/$target/)"
    if [ "$mode" = explore ]; then
      for found in "$work/artifacts/$target"/*; do
        [ -f "$found" ] && cp "$found" "fuzz/regressions/$target/explored-$(basename "$found")"
      done
      result+="; copied into fuzz/regressions/$target/"
    fi
  fi
  local executed rate used_seed
  executed=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  used_seed=$(sed -n 's/^INFO: Seed: *//p' "$log" | head -1)
  printf 'fuzz %-16s seed %-10s %8s executions (%s/s): %s\n' "$target" "${used_seed:-?}" "${executed:-?}" "${rate:-?}" "$result"
  [ "$result" = ok ]
}
export -f run_target
for target in "${targets[@]}"; do
  echo "$target ${repeatable_runs[$target]}"
done | xargs -P "$(nproc)" -n 2 bash -c 'run_target "$5" "$0" "$1" "$2" "$6" "$3" "$4"' "$mode" "$seconds" "$seed" "$work" "$build"
