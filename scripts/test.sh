#!/usr/bin/env bash
# Quick start, command 2: set up, build, and run the whole test suite (GPU tests run on
# lavapipe under the Khronos validation layer with synchronization validation), then the
# sanitizer build's tests and the repeatable fuzz run (scripts/sanitize.sh). Arguments
# go to the first ctest and skip the sanitizer step: bash scripts/test.sh -R Scene.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
if (($# == 0)); then
  bash scripts/sanitize.sh
fi
