#!/usr/bin/env bash
# Quick start, command 1: set up, build, and render the showcase scene headless: the
# labelled unwarped | warped | curvature comparison in out/default.png, and the GPU timing
# report with the compare measures (docs/reports.md) in out/report.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p out
# The built-in bumpy ball: bumps at two scales under the default lights and sky, where the
# warp's added shape contrast is plain to see.
build/bin/lightwarp render --compare --model bumpy --out out/default.png --report out/report.json "$@"
