#!/usr/bin/env python3
"""Writes a sensors CSV (README, Sensors) of up-facing points on regular grids, for timing the
sensors' gather (issue #18: 10,000 points should cost less than the solve).

    python3 bench/sensor_grid.py --rect 0,0,4,3.5 --rect 4.15,0,7.15,3.5 --z 0.8 \
        --count 10000 --out /tmp/office-10k.csv
    beamrad solve scenes/office.obj --sensors /tmp/office-10k.csv --stats /tmp/s.json ...

The points are shared among the rectangles (x0,y0,x1,y1, metres) in proportion to their areas;
each rectangle gets an nu × nv grid of cell centres (nu/nv as close to its sides' ratio as the
count allows), so the total is the requested count within a few per rectangle.
"""
import argparse
import math
import sys


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rect", action="append", required=True, help="x0,y0,x1,y1 in metres")
    parser.add_argument("--z", type=float, default=0.8, help="height of the points, metres")
    parser.add_argument("--count", type=int, default=10000, help="points in all")
    parser.add_argument("--out", required=True, help="the CSV to write")
    args = parser.parse_args()
    rects = []
    for text in args.rect:
        try:
            x0, y0, x1, y1 = (float(v) for v in text.split(","))
        except ValueError:
            sys.exit(f"--rect '{text}': expected x0,y0,x1,y1")
        if not (x1 > x0 and y1 > y0):
            sys.exit(f"--rect '{text}': x1 > x0 and y1 > y0 needed")
        rects.append((x0, y0, x1, y1))
    if args.count < len(rects):
        sys.exit("--count: at least one point per rectangle")
    total_area = sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in rects)
    lines = ["x,y,z,nx,ny,nz"]
    for x0, y0, x1, y1 in rects:
        w, h = x1 - x0, y1 - y0
        n = max(1, round(args.count * w * h / total_area))
        nu = max(1, round(math.sqrt(n * w / h)))
        nv = max(1, round(n / nu))
        for j in range(nv):
            for i in range(nu):
                x = x0 + (i + 0.5) * w / nu
                y = y0 + (j + 0.5) * h / nv
                lines.append(f"{x:.6f},{y:.6f},{args.z:.6f},0,0,1")
    with open(args.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"{len(lines) - 1} sensors written to {args.out}")


if __name__ == "__main__":
    main()
