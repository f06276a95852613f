#!/usr/bin/env bash
# Soak (docs/reliability.md): 10,000 frames of the built-in graph at 160x120 with progressive
# accumulation off; the host heap in use and device memory after frame 100 and after frame
# 10,000 must differ by under 1 %, and the final image after both must be bit-identical.
# Prints the figures, writes out/soak.json, exits non-zero when a check fails.
# Options go to `lightwarp soak` (e.g. --frames 1000, --width 320 --height 240, --model bumpy).
# LIGHTWARP_SOAK_NO_BUILD=1 skips the set-up and build (an already built build/bin/lightwarp).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -n "${LIGHTWARP_SOAK_NO_BUILD:-}" ] || bash scripts/setup.sh
mkdir -p out
build/bin/lightwarp soak --frames 10000 --check-at 100 --report out/soak.json "$@"
