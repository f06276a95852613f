#!/usr/bin/env bash
# Runs every libFuzzer target (or the ones named) for SECONDS each (default 30), as many
# at a time as there are cores, in the clang sanitizer build (build-sanitize, made here if
# missing). Seeds: fuzz/seeds/<target>, fuzz/regressions/<target> and, by path, the shared
# assets; what a run discovers is kept in build-sanitize/fuzz/corpus/<target> for the next
# run. A crash, hang (over 10 s) or out-of-memory (over 2 GiB) leaves its input in
# build-sanitize/fuzz/artifacts/<target>/ and makes the script fail. docs/fuzzing.md.
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
shift || true
all_targets=(gltf_memory gltf_files environment_map graph_json set_param shader_includes)
targets=("${@:-${all_targets[@]}}")
build=build-sanitize
assets=../shared/assets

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
  for asset in ${asset_seeds[$target]:-}; do
    [ -f "$assets/$asset" ] && ln -sf "$(realpath "$assets/$asset")" "$work/assets/$target/"
  done
done

run_target() {
  local target="$1" seconds="$2" work="$3" build="$4"
  local log="$work/$target.log"
  # stderr closed (-close_fd_mask=2): the loaders' notes would flood the log; libFuzzer
  # and the sanitizers keep reporting on a copy of it.
  if "$build/bin/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -close_fd_mask=2 -artifact_prefix="$work/artifacts/$target/" \
    "$work/corpus/$target" "fuzz/seeds/$target" "fuzz/regressions/$target" "$work/assets/$target" >"$log" 2>&1; then
    result=ok
  else
    result="FAILED (log $log, input in $work/artifacts/$target/)"
  fi
  local runs rate
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  printf 'fuzz %-16s %8s executions in %ss (%s/s): %s\n' "$target" "${runs:-?}" "$seconds" "${rate:-?}" "$result"
  [ "$result" = ok ]
}
export -f run_target
printf '%s\n' "${targets[@]}" | xargs -P "$(nproc)" -I{} bash -c 'run_target "$@"' _ {} "$seconds" "$work" "$build"
