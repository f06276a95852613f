#!/usr/bin/env bash
# Quick start, command 2: set up, build, and run the whole test suite (GPU tests run on
# lavapipe under the Khronos validation layer with synchronization validation).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
