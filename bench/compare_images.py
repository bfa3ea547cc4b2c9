#!/usr/bin/env python3
"""Error of rendered images against a reference, over the reference's crop windows.

Usage: compare_images.py REFERENCE.pfm CROPS IMAGE.pfm [IMAGE.pfm ...]
  CROPS: "x,y,w,h[;x,y,w,h...]" pixel windows (top-left origin) where the
  reference was rendered (beamrad solve --render-crop); the rest is ignored.
Prints one JSON object per image: RMSE of the linear radiance (W sr^-1 m^-2,
all channels), the same relative to the reference's mean, and the RMSE of the
8-bit sRGB values after the tone map with --exposure E (default 1), which is
what a viewer sees. Standard library only (no numpy).
"""
import argparse, array, json, math


def read_pfm(path):
    with open(path, "rb") as f:
        if f.readline().strip() != b"PF":
            raise SystemExit(f"{path}: not a 3-channel PFM")
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        data = array.array("f")
        data.frombytes(f.read())
    if scale > 0:
        data.byteswap()
    if len(data) != 3 * w * h:
        raise SystemExit(f"{path}: truncated")
    return w, h, data


def srgb8(v, exposure):
    v = min(max(v * exposure, 0.0), 1.0)
    s = 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055
    return round(255 * s)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("reference")
    ap.add_argument("crops")
    ap.add_argument("images", nargs="+")
    ap.add_argument("--exposure", type=float, default=1.0)
    args = ap.parse_args()
    w, h, ref = read_pfm(args.reference)
    windows = [tuple(map(int, c.split(","))) for c in args.crops.split(";") if c]
    index = []  # offsets into the bottom-to-top PFM rows
    for x0, y0, cw, ch in windows:
        for y in range(y0, y0 + ch):
            row = (h - 1 - y) * w
            index.extend(3 * (row + x) for x in range(x0, x0 + cw))
    mean = sum(ref[i + k] for i in index for k in range(3)) / (3 * len(index))
    for path in args.images:
        iw, ih, img = read_pfm(path)
        if (iw, ih) != (w, h):
            raise SystemExit(f"{path}: {iw}x{ih}, the reference is {w}x{h}")
        se = se8 = 0.0
        for i in index:
            for k in range(3):
                d = img[i + k] - ref[i + k]
                se += d * d
                d8 = srgb8(img[i + k], args.exposure) - srgb8(ref[i + k], args.exposure)
                se8 += d8 * d8
        n = 3 * len(index)
        rmse = math.sqrt(se / n)
        print(json.dumps({"image": path, "pixels": len(index), "rmse": rmse,
                          "rmse_relative": rmse / mean if mean > 0 else None,
                          "rmse_srgb8": math.sqrt(se8 / n)}))


if __name__ == "__main__":
    main()
