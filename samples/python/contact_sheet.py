#!/usr/bin/env python3
"""A contact sheet: every model of a folder as unwarped | warped | curvature, with its measures.

    PYTHONPATH=build/python python3 samples/python/contact_sheet.py ../shared/assets/models \
        --up nefertiti.glb=z --out out/contact_sheet.png

Each model renders once with compare=True (the panels share the unwarped image's exposure);
the sheet is one grid image, its measures (local contrast r = 2 and r = 5, mean luminance,
warped / unwarped) in each cell's title with matplotlib, and in a JSON file beside the image.
"""
import argparse
import json
import pathlib
import sys

import numpy as np

import lightwarp

MODEL_SUFFIXES = {".gltf", ".glb", ".ply", ".obj", ".stl"}


def measures_text(compare):
    contrast = {entry["radius"]: entry["ratio"] for entry in compare["local_contrast"]}
    return (f"contrast r2 x{contrast[2]:.2f}, r5 x{contrast[5]:.2f}, "
            f"luminance x{compare['mean_luminance']['ratio']:.3f}")


def write_sheet(path, cells, columns):
    """cells: [(name, image, text)]. matplotlib where present, else a plain grid via OpenImageIO."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        plt = None
    rows = (len(cells) + columns - 1) // columns
    if plt:
        height, width = cells[0][1].shape[:2]
        figure, axes = plt.subplots(rows, columns, figsize=(columns * width / 100, rows * (height + 40) / 100), dpi=100,
                                    squeeze=False)
        for axis in axes.flat:
            axis.axis("off")
        for axis, (name, image, text) in zip(axes.flat, cells):
            axis.imshow(image)
            axis.set_title(f"{name}\n{text}", fontsize=8)
        figure.tight_layout()
        figure.savefig(path)
        return
    import OpenImageIO as oiio
    height, width = cells[0][1].shape[:2]
    grid = np.zeros((rows * height, columns * width, 4), np.float32)
    for i, (_, image, _) in enumerate(cells):
        r, c = divmod(i, columns)
        grid[r * height:(r + 1) * height, c * width:(c + 1) * width] = image
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(grid.shape[1], grid.shape[0], 4, "uint8"))
    out.write_image(grid)
    out.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("folder", type=pathlib.Path, help="a folder of .gltf/.glb/.ply/.obj/.stl models")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/contact_sheet.png"))
    parser.add_argument("--env", help="a lat-long environment map (default: the procedural sky)")
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=240)
    parser.add_argument("--frames", type=int, default=4)
    parser.add_argument("--columns", type=int, default=2)
    parser.add_argument("--up", action="append", default=[], metavar="FILE=z",
                        help="a model modelled with +Z up, by file name (as lightwarp gallery --up)")
    parser.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE", help="as lightwarp render --set")
    args = parser.parse_args()

    models = sorted(p for p in args.folder.iterdir() if p.suffix.lower() in MODEL_SUFFIXES)
    if not models:
        sys.exit(f"contact_sheet: {args.folder}: no model files")
    params = dict(assignment.split("=", 1) for assignment in args.set)
    up = dict(assignment.split("=", 1) for assignment in args.up)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    cells, table = [], {}
    for model in models:
        try:
            result = lightwarp.render(str(model), env=args.env, width=args.width, height=args.height, frames=args.frames,
                                      up=up.get(model.name), params=params, compare=True)
        except lightwarp.Error as error:
            print(f"contact_sheet: skipped {error}", file=sys.stderr)
            continue
        cells.append((model.name, result.image, measures_text(result.compare["warped"])))
        table[model.name] = result.compare
        print(f"{model.name}: {measures_text(result.compare["warped"])}")
    if not cells:
        sys.exit("contact_sheet: no model rendered")
    write_sheet(args.out, cells, args.columns)
    args.out.with_suffix(".json").write_text(json.dumps(table, indent=2))
    print(f"wrote {args.out} and {args.out.with_suffix('.json')}")


if __name__ == "__main__":
    try:
        main()
    except lightwarp.Error as error:
        sys.exit(f"contact_sheet: {error}")
