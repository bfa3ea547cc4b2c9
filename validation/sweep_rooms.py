#!/usr/bin/env python3
"""Issue 18, the partitioned room's ceiling pattern: a sweep and the profile behind it.

    python3 validation/sweep_rooms.py [BEAMRAD] [--room partitions] [--profile]
                                      [-- "FLAGS" "FLAGS" ...]

For each quoted flag set (the empty string: the defaults) solves the room
(validation/box_rooms.py) with --threads 2 and prints max / mean / signed
error against the committed Mitsuba reference (as check_rooms.py) and the
mean signed error of three groups of ceiling sensors: the central bay next to
the partitions (x = 3.9, 6.1; y < 4), the central bay's middle (x = 5,
y < 4) and the side bays (x < 3 or x > 7, y < 4).

--profile prints the closed-form direct irradiance (no beamrad) on the
partition face x = 3.4 (facing +x, y = 2.5) at the vertices of its top
0.25 m elements, the mean of each element's two vertices (what a linear
element radiates) and the element's true mean (a 200-point midpoint rule):
the luminaire is flush in the ceiling, so the profile falls to 0 at the
ceiling and is concave there, and the vertex mean reads it low.
"""
import math
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True
sys.path.insert(0, HERE)
import box_rooms  # noqa: E402
import check_rooms  # noqa: E402


def profile():
    occ = check_rooms.occluders("partitions")

    def e(z):
        return math.pi * box_rooms.KE * check_rooms.direct_factor((3.4, 2.5, z), (1, 0, 0), occ)

    print("| element z | E at bottom vertex | E at top vertex | vertex mean | true mean | vertex mean / true - 1 |")
    print("|---|---|---|---|---|---|")
    h, n = 0.25, 200
    for z0 in (2.75, 2.5, 2.25, 2.0):
        lo, hi = e(z0), e(z0 + h)
        mean = sum(e(z0 + (i + 0.5) * h / n) for i in range(n)) / n
        print("| %.2f – %.2f m | %.4f | %.4f | %.4f | %.4f | %+.2f %% |" % (
            z0, z0 + h, lo, hi, (lo + hi) / 2, mean, 100 * ((lo + hi) / 2 / mean - 1)))


def main(argv):
    args = list(argv[1:])
    flag_sets = []
    if "--" in args:
        flag_sets = args[args.index("--") + 1:]
        args = args[:args.index("--")]
    beamrad, room = "build/apps/beamrad", "partitions"
    while args:
        a = args.pop(0)
        if a == "--room":
            room = args.pop(0)
        elif a == "--profile":
            profile()
            if not flag_sets:
                return 0
        else:
            beamrad = a
    flag_sets = flag_sets or [""]
    wd = tempfile.mkdtemp(prefix="beamrad-sweep-")
    box_rooms.main(["box_rooms.py", wd])
    ref = check_rooms.read_mitsuba(os.path.join(check_rooms.RESULTS, "mitsuba_box_%s_d-1.csv" % room), room)
    sensors = box_rooms.room_sensors(room)
    ceiling = [(i, p) for i, (k, p, _) in enumerate(sensors) if k == "ceiling" and p[1] < 4]
    groups = [("central bay, x = 3.9 / 6.1", [i for i, p in ceiling if p[0] in (3.9, 6.1)]),
              ("central bay, x = 5", [i for i, p in ceiling if p[0] == 5.0]),
              ("side bays", [i for i, p in ceiling if p[0] < 3 or p[0] > 7])]
    print("| flags | max / mean / signed | over 1 % | " + " | ".join("ceiling, %s" % g for g, _ in groups) + " |")
    print("|---|---|---|" + "---|" * len(groups))
    for flags in flag_sets:
        r = check_rooms.solve(beamrad, wd, room, room, "sweep", flags.split(), ["--threads", "2"])
        err = [b / x[0] - 1 for b, x in zip(r, ref)]
        print("| %s | %.2f / %.2f / %+.2f %% | %d | %s |" % (
            flags or "(defaults)", *check_rooms._stats(err), sum(abs(x) > 0.01 for x in err),
            " | ".join("%+.2f %%" % (100 * sum(err[i] for i in idx) / len(idx)) for _, idx in groups)),
            flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
