#!/usr/bin/env python3
"""The corner over-estimate of coarse patches on the box rooms (issue 18, point 3).

    python3 validation/check_corner.py BEAMRAD [BEAMRAD2 ...] [--workdir DIR] [-- OPTS]

For each binary and each room of validation/box_rooms.py, solves at
--patch-size 1 (the default patches) and at --patch-size 0.25 (both with
--converge 0.001 --tolerance 0.001, the default 0.25 m mesh) and prints, per
sensor kind, the mean and the range of the coarse reading against the fine one,
plus the solve time of the default settings (no options but OPTS). With a patch
that shoots its unshot radiosity as if uniform, points 0.25 m from two walls read
high with 1 m patches (docs/VALIDATION.md); the fine patches are the reference
here. OPTS go to every run (e.g. --threads 2). Several binaries are run side by
side, in turn, room by room, so their solve times compare.
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import box_rooms  # noqa: E402

TIGHT = ["--converge", "0.001", "--tolerance", "0.001"]
SETTINGS = [
    ("coarse", ["--patch-size", "1"] + TIGHT),
    ("fine", ["--patch-size", "0.25"] + TIGHT),
    ("default", []),
]


def solve(beamrad, workdir, room, tag, flags, extra):
    out = os.path.join(workdir, "%s-%s.csv" % (room, tag))
    stats = os.path.join(workdir, "%s-%s.json" % (room, tag))
    cmd = [beamrad, "solve", os.path.join(workdir, room + ".obj"), "-q", "--sensors",
           os.path.join(workdir, "sensors.csv"), "--sensors-out", out, "--stats", stats] + flags + extra
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return [float(r["illuminance_lux"]) for r in csv.DictReader(open(out))], json.load(open(stats))


def main(argv):
    args = list(argv[1:])
    extra = []
    if "--" in args:
        extra = args[args.index("--") + 1:]
        args = args[:args.index("--")]
    workdir = None
    binaries = []
    while args:
        a = args.pop(0)
        if a == "--workdir":
            workdir = args.pop(0)
        else:
            binaries.append(a)
    binaries = binaries or ["build/apps/beamrad"]
    workdir = workdir or tempfile.mkdtemp(prefix="beamrad-corner-")
    os.makedirs(workdir, exist_ok=True)
    box_rooms.main(["box_rooms.py", workdir])
    kinds = [k for k, _, _ in box_rooms.sensors(True)]
    for room in ("open", "partitions"):
        runs = {}
        for name, flags in SETTINGS:
            for b, beamrad in enumerate(binaries):
                runs[(b, name)] = solve(beamrad, workdir, room, "%d-%s" % (b, name), flags, extra)
        print("\n### %s room: 1 m patches against 0.25 m patches\n" % room)
        print("| binary | kind | sensors | mean | range |")
        print("|---|---|---|---|---|")
        for b, beamrad in enumerate(binaries):
            coarse, fine = runs[(b, "coarse")][0], runs[(b, "fine")][0]
            for kind in dict.fromkeys(kinds):
                d = [100 * (coarse[i] / fine[i] - 1) for i, k in enumerate(kinds) if k == kind]
                print("| %s | %s | %d | %+.2f %% | %+.2f … %+.2f %% |" % (
                    beamrad, kind, len(d), sum(d) / len(d), min(d), max(d)))
        print("\n| binary | default shots | default solve s | coarse solve s | fine solve s |")
        print("|---|---|---|---|---|")
        for b, beamrad in enumerate(binaries):
            print("| %s | %d | %.2f | %.2f | %.2f |" % (
                beamrad, runs[(b, "default")][1]["shots"], runs[(b, "default")][1]["time_solve_s"],
                runs[(b, "coarse")][1]["time_solve_s"], runs[(b, "fine")][1]["time_solve_s"]))
    print("\n(work files in %s)" % workdir)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
