#!/usr/bin/env bash
# Runs the randomized tests over N fresh seeds each (default 500) and lists the failing seeds.
# docs/testing.md. The suite itself draws fixed seeds (tests/support/test_seed.hpp); here every
# test that draws one runs again with LIGHTWARP_TEST_SEED=random, N rounds in one process per
# test program (--gtest_repeat), as many programs at a time as there are cores.
#   bash scripts/explore.sh [N] [PROGRAM[/REGEX]...]   e.g. bash scripts/explore.sh 500 test_lighting/Reference
# /REGEX keeps the program's randomized tests whose names match it (grep -E); LIGHTWARP_EXPLORE_DIR
# (default build/explore) holds the logs. A failure replays with
# LIGHTWARP_TEST_SEED=<seed> build/bin/<program> --gtest_filter=<test>.
set -euo pipefail
cd "$(dirname "$0")/.."
rounds="${1:-500}"
shift || true
ninja -C build >/dev/null
out="${LIGHTWARP_EXPLORE_DIR:-build/explore}"
rm -rf "$out"
mkdir -p "$out"
programs=()
declare -A patterns=()
if (($#)); then
  for request in "$@"; do
    programs+=("${request%%/*}")
    [[ "$request" == */* ]] && patterns[${request%%/*}]="${request#*/}"
  done
else
  for program in build/bin/test_*; do programs+=("$(basename "$program")"); done
fi

# Discovery: one round of every program with fixed seeds; a test that prints "seed N" is randomized.
discover() {
  local program="$1" out="$2"
  : >"$out/$program.tests"
  # Programs that never link the seed function have no randomized test.
  grep -qa "replay with LIGHTWARP_TEST_SEED" "build/bin/$program" || return 0
  "build/bin/$program" --gtest_brief=0 >"$out/$program.discover.log" 2>&1 || true
  awk '/^\[ RUN      \]/ { test = $4 } /^seed [0-9]+ \(replay/ && test != "" { print test; test = "" }' \
    "$out/$program.discover.log" >"$out/$program.tests"
}
# Exploration: the randomized tests of one program, `rounds` times, each with a fresh seed.
explore() {
  local program="$1" out="$2" rounds="$3"
  [ -s "$out/$program.tests" ] || return 0
  LIGHTWARP_TEST_SEED=random "build/bin/$program" --gtest_filter="$(paste -sd: "$out/$program.tests")" \
    --gtest_repeat="$rounds" >"$out/$program.log" 2>&1 || true
  # One line per run: program test seed result.
  awk -v program="$program" '
    /^\[ RUN      \]/ { test = $4; seed = "?" }
    /^seed [0-9]+ \(replay/ { seed = $2 }
    /^\[       OK \]/ && $4 == test { print program, test, seed, "ok"; test = "" }
    /^\[  FAILED  \]/ && $4 == test && $5 ~ /^\(/ { print program, test, seed, "FAILED"; test = "" }
    END { if (test != "") print program, test, seed, "CRASHED" }' "$out/$program.log" >"$out/$program.runs"
}
export -f discover explore
printf '%s\n' "${programs[@]}" | xargs -P "$(nproc)" -I{} bash -c 'discover "$@"' _ {} "$out"
for program in "${!patterns[@]}"; do
  grep -E "${patterns[$program]}" "$out/$program.tests" >"$out/$program.kept" || true
  mv "$out/$program.kept" "$out/$program.tests"
done
printf '%s\n' "${programs[@]}" | xargs -P "$(nproc)" -I{} bash -c 'explore "$@"' _ {} "$out" "$rounds"

cat "$out"/*.runs >"$out/all.runs" 2>/dev/null || true
awk '{ runs[$1 " " $2]++; if ($4 != "ok") { failed[$1 " " $2]++; seeds[$1 " " $2] = seeds[$1 " " $2] " " $3 } }
  END {
    for (t in runs) printf "%-60s %5d runs %4d failed%s\n", t, runs[t], failed[t], (t in seeds) ? ":" seeds[t] : ""
  }' "$out/all.runs" | sort
tests=$(awk '{ print $1 " " $2 }' "$out/all.runs" | sort -u | wc -l)
runs=$(wc -l <"$out/all.runs")
failures=$(awk '$4 != "ok"' "$out/all.runs" | wc -l)
echo "explore: $tests randomized tests, $runs runs, $failures failed (logs in $out/)"
((failures == 0))
