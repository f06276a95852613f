#!/usr/bin/python3
"""RMS error of surface luminance relative to the mean reference luminance (measured in
docs/lighting_measurements.md): noise_error.py REFERENCE.exr IMAGE.exr... prints, per image, the
RMS over surface pixels (reference alpha 1) of (Y - Y_ref) / mean(Y_ref), its median |error|
and the relative shift of the mean. A local measuring tool: it needs numpy and OpenImageIO,
which CI does not have; no test uses it."""
import sys

import numpy as np
import OpenImageIO as oiio


def read(path):
    image = oiio.ImageBuf(path)
    pixels = image.get_pixels(oiio.FLOAT)
    if pixels is None or pixels.size == 0:
        sys.exit(f"{path}: cannot read")
    return pixels


def luminance(rgba):
    return 0.2126 * rgba[..., 0] + 0.7152 * rgba[..., 1] + 0.0722 * rgba[..., 2]


reference = read(sys.argv[1])
surface = reference[..., 3] > 0.5
y_ref = luminance(reference)[surface]
mean = y_ref.mean()
for path in sys.argv[2:]:
    error = (luminance(read(path))[surface] - y_ref) / mean
    print(f"{path}: rms {100 * np.sqrt(np.mean(error ** 2)):.2f}% median {100 * np.median(np.abs(error)):.2f}% "
          f"mean {100 * error.mean():+.2f}%")
