#!/usr/bin/env python3
"""A parameter sweep: local contrast of the warped image against one parameter.

    PYTHONPATH=build/python python3 samples/python/parameter_sweep.py --model ../shared/assets/models/bunny.glb \
        --param lighting.strength --values 0,0.5,1,1.5,2,3 --out out/sweep.png

One Session renders every value: the scene loads once, and with a still camera only the
lighting and what follows re-run (a change of the analysis scale re-runs the analysis too).
Writes the measures as CSV, and a plot of the warped / unwarped local contrast (r = 2, r = 5)
and mean luminance against the parameter with matplotlib where present.
"""
import argparse
import pathlib
import sys

import lightwarp


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--model", default="bumpy", help="a model file or built-in model (default bumpy)")
    parser.add_argument("--env", help="a lat-long environment map (default: the procedural sky)")
    parser.add_argument("--param", default="lighting.strength", help="node.param to sweep (default lighting.strength)")
    parser.add_argument("--values", default="0,0.25,0.5,0.75,1,1.5,2,3", help="comma-separated values")
    parser.add_argument("--width", type=int, default=400)
    parser.add_argument("--height", type=int, default=300)
    parser.add_argument("--frames", type=int, default=4)
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/sweep.png"))
    args = parser.parse_args()
    try:
        values = [float(v) for v in args.values.split(",")]
    except ValueError:
        sys.exit(f"parameter_sweep: --values: numbers separated by commas, got '{args.values}'")

    try:
        rows = sweep(args, values)
    except lightwarp.Error as error:
        sys.exit(f"parameter_sweep: {error}")
    write_outputs(args, values, rows)


def sweep(args, values):
    """(value, contrast r2, contrast r5, luminance) per value, from one Session."""
    rows = []
    with lightwarp.Session(args.model, env=args.env, width=args.width, height=args.height, compare=True) as session:
        for value in values:
            session.set(args.param, value)
            compare = session.render(frames=args.frames).compare["warped"]
            contrast = {entry["radius"]: entry["ratio"] for entry in compare["local_contrast"]}
            rows.append((value, contrast[2], contrast[5], compare["mean_luminance"]["ratio"]))
            print(f"{args.param} = {value:g}: contrast r2 x{contrast[2]:.3f}, r5 x{contrast[5]:.3f}, "
                  f"luminance x{rows[-1][3]:.3f}")
    return rows


def write_outputs(args, values, rows):
    args.out.parent.mkdir(parents=True, exist_ok=True)
    csv = args.out.with_suffix(".csv")
    csv.write_text(f"{args.param},contrast_r2,contrast_r5,luminance\n" + "".join(",".join(f"{x:.6g}" for x in row) + "\n"
                                                                          for row in rows))
    print(f"wrote {csv}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("parameter_sweep: no matplotlib (python3-matplotlib): no plot", file=sys.stderr)
        return
    figure, axis = plt.subplots(figsize=(6, 4), dpi=100)
    axis.plot(values, [r[1] for r in rows], "o-", label="local contrast r = 2")
    axis.plot(values, [r[2] for r in rows], "s-", label="local contrast r = 5")
    axis.plot(values, [r[3] for r in rows], "^--", label="mean luminance")
    axis.axhline(1.0, color="gray", linewidth=0.8)
    axis.set_xlabel(args.param)
    axis.set_ylabel("warped / unwarped")
    axis.set_title(pathlib.Path(args.model).name)
    axis.legend()
    figure.tight_layout()
    figure.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
