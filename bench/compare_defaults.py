#!/usr/bin/env python3
"""The default solve of two beamrad binaries, side by side (issue 18: "the default solve is no
more than 1.3x slower than today's default").

    python3 bench/compare_defaults.py OLD/apps/beamrad NEW/apps/beamrad [--repeat 3] [--floor]

Runs `beamrad solve SCENE -q --threads 1 --stats S.json` with no other option (the box rooms
with their sensors, `--sensors ... --sensors-out ...`, as a lighting engineer would run them)
for each scene, the two binaries alternating, and prints each binary's median `time_solve_s`
(min - max) and the ratio new / old. Scenes: scenes/office.obj, the three box rooms of
validation/box_rooms.py (open, partitions, furnished) and, with --floor, `beamrad gen
office-floor` (a minute or two per solve). Everything is written to a temporary folder.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def solve(beamrad, scene, extra, stats):
    cmd = [beamrad, "solve", scene, "-q", "--threads", "1", "--stats", stats] + extra
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(stats) as f:
        s = json.load(f)
    return s["time_solve_s"], s.get("shots")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--floor", action="store_true", help="also the generated office floor")
    args = parser.parse_args()
    work = tempfile.mkdtemp(prefix="beamrad-defaults-")
    subprocess.run([sys.executable, os.path.join(ROOT, "validation", "box_rooms.py"), work],
                   check=True, stdout=subprocess.DEVNULL)
    out = os.path.join(work, "out")
    scenes = [("office.obj", os.path.join(ROOT, "scenes", "office.obj"), ["-o", out + ".ply"])]
    for room, sensors in (("open", "sensors.csv"), ("partitions", "sensors.csv"),
                          ("furnished", "furnished_sensors.csv")):
        scenes.append((room, os.path.join(work, room + ".obj"),
                       ["--sensors", os.path.join(work, sensors), "--sensors-out", out + ".csv",
                        "-o", out + ".ply"]))
    if args.floor:
        floor = os.path.join(work, "floor.obj")
        subprocess.run([args.new, "gen", "office-floor", "-o", floor], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        scenes.append(("office floor", floor, ["-o", out + ".ply"]))
    print("| scene | old: time_solve_s median (min - max), shots | new | new / old |")
    print("|---|---|---|---|")
    for name, scene, extra in scenes:
        times = {"old": [], "new": []}
        shots = {}
        for _ in range(args.repeat):
            for tag in ("old", "new"):
                t, n = solve(getattr(args, tag), scene, extra, os.path.join(work, tag + ".json"))
                times[tag].append(t)
                shots[tag] = n
        cells = []
        for tag in ("old", "new"):
            v = times[tag]
            cells.append(f"{statistics.median(v):.3f} s ({min(v):.3f} - {max(v):.3f}), "
                         f"{shots[tag]} shots")
        ratio = statistics.median(times["new"]) / statistics.median(times["old"])
        print(f"| {name} | {cells[0]} | {cells[1]} | {ratio:.2f} |", flush=True)


if __name__ == "__main__":
    main()
