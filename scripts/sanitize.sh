#!/usr/bin/env bash
# The AddressSanitizer + UndefinedBehaviorSanitizer build (build-sanitize: clang, with
# libFuzzer's coverage instrumentation, so the fuzz programs come from the same objects)
# and its tests, then the repeatable run of every fuzz target (scripts/fuzz.sh: a fixed seed and
# number of executions).
# By default the tests are the ones that reach the parsers and the graph (what CI runs);
# --all builds and runs the whole suite. docs/fuzzing.md.
#   bash scripts/sanitize.sh [--all]
#   bash scripts/sanitize.sh --configure    only configure build-sanitize (fuzz.sh uses it)
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-sanitize
if [ ! -f "$build/build.ninja" ]; then
  launcher=()
  if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
  # -O1 with line tables: the usual sanitizer settings, and half the compile time of -O2 -g.
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
    -DCMAKE_CXX_COMPILER=clang++ \
    -DLIGHTWARP_FUZZ=ON -DLIGHTWARP_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
fi
[ "${1:-}" = --configure ] && exit 0

if [ "${1:-}" = --all ]; then
  ninja -C "$build"
else
  ninja -C "$build" test_scene test_scene_formats test_image_io test_node_graph test_shader_compiler test_environment test_fuzz_inputs
fi
# Test programs not built here are listed by ctest as <program>_NOT_BUILT.
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" -E '_NOT_BUILT$'
bash scripts/fuzz.sh
