#!/usr/bin/env bash
# Cost of the lighting pass (issue 10 item 4, docs/lighting_measurements.md):
# WarpedLighting nodes side by side in one graph, rendered in the same frames, so that their
# GPU times are comparable on a shared machine: the forward form (the reference of the cost
# budget), the exact MIS path (env_lights 0) and the default path with K environment lights.
#   scripts/measure_cost.sh [--env MAP.hdr] [--model MODEL] [--frames N] [render options]...
# Prints the summary line (median GPU ms per pass); each node appears twice (a, b).
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
graph=$work/graph.json
variants=${VARIANTS:-"forward:form=forward,env_lights=0 mis:env_lights=0 k8:env_lights=8 k16:env_lights=16 k32:env_lights=32 k64:env_lights=64"}
/usr/bin/python3 - "$graph" $variants <<'PY'
import json, sys
nodes = [{"name": "gbuffer", "type": "GBuffer", "params": {}}, {"name": "shape", "type": "ShapeAnalysis", "params": {}}]
connections = ["gbuffer.normal -> shape.normal", "gbuffer.depth -> shape.depth"]
outputs = []
for copy in "ab":
    for variant in sys.argv[2:]:
        name, settings = variant.split(":")
        params = {"lights": []}
        for setting in settings.split(","):
            key, value = setting.split("=")
            params[key] = int(value) if value.lstrip("-").isdigit() else {"true": True, "false": False}.get(value, value)
        node = name + "_" + copy
        nodes.append({"name": node, "type": "WarpedLighting", "params": params})
        connections += [f"gbuffer.{slot} -> {node}.{slot}" for slot in ("normal", "depth", "albedo")]
        connections.append(f"shape.curvature -> {node}.curvature")
        outputs.append(node + ".color")
json.dump({"lightwarp_graph": "1.0", "nodes": nodes, "connections": connections, "outputs": outputs}, open(sys.argv[1], "w"))
PY
build/bin/lightwarp render --graph "$graph" --frames 12 --out "$work/out.png" "$@" | grep "GPU ms"
