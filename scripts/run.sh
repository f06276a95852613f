#!/usr/bin/env bash
# Quick start, command 1: set up, build, and render the default scene headless with its
# GPU timing report under out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p out
build/bin/lightwarp render --out out/default.png --report out/report.json "$@"
