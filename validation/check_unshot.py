#!/usr/bin/env python3
"""The light still unshot and closed-room energy on the box rooms (issue 18).

    python3 validation/check_unshot.py [BEAMRAD] [--workdir DIR] [-- OPTS]

Builds the rooms of validation/box_rooms.py, solves each at the default
settings, at the tight settings (--converge 0.001 --tolerance 0.001) and at the
reference settings (--converge 0.0001 --tolerance 0, the same mesh), and prints
a Markdown table of the per-sensor error of the default and tight readings
against the reference, with the readings that leave the unshot estimate out
(illuminance_lux_shot) beside them, plus each run's shots, solve time, escaped
power and largest error estimate. OPTS go to every run (e.g. --threads 1).

The reference is beamrad itself, converged 100 times further: it measures what
stopping early costs (and what the unshot estimate gives back), not the
discretisation error shared by all runs; docs/VALIDATION.md says what an
independent reference adds. Exits 1 when a default reading is off by more than
1 % or a closed room loses more than 1e-5 of its emitted power.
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

SETTINGS = [
    ("default", []),
    ("tight", ["--converge", "0.001", "--tolerance", "0.001"]),
    ("reference", ["--converge", "0.0001", "--tolerance", "0"]),
]


def solve(beamrad, workdir, room, name, flags, extra):
    out = os.path.join(workdir, "%s-%s.csv" % (room, name))
    stats = os.path.join(workdir, "%s-%s.json" % (room, name))
    cmd = [beamrad, "solve", os.path.join(workdir, room + ".obj"), "-q", "--sensors",
           os.path.join(workdir, "sensors.csv"), "--sensors-out", out, "--stats", stats,
           "-o", os.path.join(workdir, "%s-%s.vtp" % (room, name))] + flags + extra
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return list(csv.DictReader(open(out))), json.load(open(stats))


def main(argv):
    beamrad = "build/apps/beamrad"
    workdir = None
    extra = []
    args = list(argv[1:])
    if "--" in args:
        extra = args[args.index("--") + 1:]
        args = args[:args.index("--")]
    while args:
        a = args.pop(0)
        if a == "--workdir":
            workdir = args.pop(0)
        else:
            beamrad = a
    workdir = workdir or tempfile.mkdtemp(prefix="beamrad-unshot-")
    os.makedirs(workdir, exist_ok=True)
    box_rooms.main(["box_rooms.py", workdir])
    kinds = [k for k, _, _ in box_rooms.sensors(True)]
    failed = False
    for room in ("open", "partitions"):
        runs = {name: solve(beamrad, workdir, room, name, flags, extra) for name, flags in SETTINGS}
        ref = [float(r["illuminance_lux"]) for r in runs["reference"][0]]
        print("\n### %s room\n" % room)
        print("| run | shots | solve s | escaped / emitted | stopped by | max est. error | "
              "max abs error | mean abs error | max abs error without the estimate |")
        print("|---|---|---|---|---|---|---|---|---|")
        for name, _ in SETTINGS:
            rows, st = runs[name]
            errs = [float(r["illuminance_lux"]) / e - 1 for r, e in zip(rows, ref)]
            raw = [float(r["illuminance_lux_shot"]) / e - 1 for r, e in zip(rows, ref)]
            est = max(float(r["error_estimate_lux"]) / float(r["illuminance_lux"]) for r in rows)
            esc = st["escaped_power_w"][1] / st["emitted_power_w"][1]
            print("| %s | %d | %.2f | %.1e | %s | %.3f %% | %.3f %% | %.3f %% | %.3f %% |" % (
                name, st["shots"], st["time_solve_s"], esc, st["stopped_by"], 100 * est,
                100 * max(map(abs, errs)), 100 * sum(map(abs, errs)) / len(errs),
                100 * max(map(abs, raw))))
            if abs(esc) > 1e-5:
                failed = True
            if name == "default" and max(map(abs, errs)) > 0.01:
                failed = True
        print("\n| kind | sensors | default error range | tight error range | default without the estimate |")
        print("|---|---|---|---|---|")
        for kind in dict.fromkeys(kinds):
            idx = [i for i, k in enumerate(kinds) if k == kind]

            def rng(name, col):
                v = [100 * (float(runs[name][0][i][col]) / ref[i] - 1) for i in idx]
                return "%+.2f … %+.2f %%" % (min(v), max(v))
            print("| %s | %d | %s | %s | %s |" % (kind, len(idx), rng("default", "illuminance_lux"),
                                                 rng("tight", "illuminance_lux"),
                                                 rng("default", "illuminance_lux_shot")))
    print("\ncheck_unshot.py: %s (work files in %s)" % ("FAIL" if failed else "PASS", workdir))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
