#!/usr/bin/env bash
# Noise of the environment lighting (issue 10 item 4, docs/lighting.md "Measured noise and
# cost"): per map and material, the environment alone (no delta lights) on bunny 320x240, a
# converged reference and the default estimator after 1 and 16 frames, each compared with the
# reference by scripts/noise_error.py (numpy + OpenImageIO: a local tool, not for CI).
#   scripts/measure_noise.sh OUT_DIR [--set NODE.PARAM=VALUE]...   (extra settings: the tested path)
# The reference: MIS, 256 samples x 6 accumulated frames of the residual with the excess of the
# map as 4096 lights (at T = 2 x mean one light per one or two excess texels, a sub-texel
# point-light bias; at 0.7, tens of texels per light, glossy references agree with those of T = 2
# within 0.6% RMS), seed 1000003; the first line compares the exact path with it (env_lights 0, the
# whole map sampled, 256 x 16 samples): their difference is mostly the exact path's noise.
set -euo pipefail
out=${1:?usage: measure_noise.sh OUT_DIR [--set ...]...}
shift
cd "$(dirname "$0")/.."
lightwarp=build/bin/lightwarp
env_dir=${ENV_DIR:-../shared/assets/env}
model=${MODEL:-../shared/assets/models/bunny.glb}
maps=${MAPS:-studio_small_03_1k venice_sunset_1k grace_latlong_256}
materials=${MATERIALS:-lambert glossy}
mkdir -p "$out"
render() {  # render NAME MAP MATERIAL FRAMES SETTINGS...
    local name=$1 map=$2 material=$3 frames=$4
    shift 4
    [ -f "$out/$name.exr" ] && return 0  # references are reused across runs
    "$lightwarp" render --model "$model" --env "$env_dir/$map.hdr" --width 320 --height 240 --frames "$frames" \
        --set 'lighting.lights=[]' --set "lighting.material=$material" "$@" --aov "color=$out/$name.exr" \
        --out "$out/$name.png" > /dev/null
}
for map in $maps; do
    for material in $materials; do
        ref=$map.$material.ref
        render "$ref" "$map" "$material" 6 --set lighting.env_samples=256 --set lighting.env_lights=4096 \
            --set lighting.seed=1000003
        render "$ref.exact" "$map" "$material" 16 --set lighting.env_samples=256 --set lighting.env_lights=0 \
            --set lighting.seed=1000003
        rm -f "$out/$map.$material.f1.exr" "$out/$map.$material.f16.exr"
        render "$map.$material.f1" "$map" "$material" 1 "$@"
        render "$map.$material.f16" "$map" "$material" 16 "$@"
        echo "== $map $material"
        /usr/bin/python3 scripts/noise_error.py "$out/$ref.exr" "$out/$ref.exact.exr" "$out/$map.$material.f1.exr" \
            "$out/$map.$material.f16.exr"
    done
done
