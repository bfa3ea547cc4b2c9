#!/usr/bin/env python3
"""Direct light of beamrad against the closed form (requirement 11, direct part).

    python3 validation/check_direct.py [BEAMRAD] [--workdir DIR] [-- extra beamrad options]

BEAMRAD: the beamrad executable (default $BEAMRAD, else build-val/apps/beamrad).
Writes the room (validation/room.py) into DIR (default: a temporary folder),
solves the rho = 0 variant room_black.obj at the default settings (so the
total irradiance beamrad reports IS the direct irradiance: nothing reflects),
and compares every channel of every sensor with pi * Ke * F from Howell B-3
(up-facing sensors) or Lambert's polygon formula (wall sensors). Prints a
table, the max and mean relative error (all sensors, then per kind: floor,
desk, wall); exits 1 when the max is above 2 %. Options after `--` go to
every beamrad run (e.g. `-- --threads 1`, or `-- --converge 0.001`).
"""
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, HERE)
import room  # noqa: E402

TOLERANCE = 0.02


def default_binary():
    return os.environ.get("BEAMRAD") or os.path.join(HERE, "..", "build-val", "apps", "beamrad")


def read_sensor_output(path):
    rows = []
    with open(path) as f:
        header = f.readline().strip().split(",")
        # The first ten columns; later ones (illuminance_lux_shot, unshot_lux,
        # error_estimate_lux, error_bound_lux) are read where needed.
        assert header[:10] == ["x", "y", "z", "nx", "ny", "nz", "E_r", "E_g", "E_b", "illuminance_lux"], header
        for line in f:
            if line.strip():
                rows.append([float(v) for v in line.split(",")])
    return rows


def run_beamrad(binary, workdir, stem, tag, extra):
    out = os.path.join(workdir, "%s_%s.csv" % (stem, tag))
    cmd = [binary, "solve", os.path.join(workdir, stem + ".obj"),
           "--sensors", os.path.join(workdir, "sensors.csv"), "--sensors-out", out,
           "--stats", os.path.join(workdir, "%s_%s.json" % (stem, tag)), "-q"] + list(extra)
    print("$ " + " ".join(cmd))
    subprocess.run(cmd, check=True)
    return read_sensor_output(out)


def main(argv):
    args = argv[1:]
    extra = []
    if "--" in args:
        extra = args[args.index("--") + 1:]
        args = args[:args.index("--")]
    workdir = None
    if "--workdir" in args:
        k = args.index("--workdir")
        workdir = args[k + 1]
        del args[k:k + 2]
    binary = args[0] if args else default_binary()
    tmp = None
    if workdir is None:
        tmp = tempfile.TemporaryDirectory()
        workdir = tmp.name
    room.main(["room.py", workdir])
    rows = run_beamrad(binary, workdir, "room_black", "default", extra)
    assert len(rows) == len(room.SENSORS)

    print("%-5s %-22s %-10s %12s %12s %10s" % ("kind", "position", "method", "E closed", "E beamrad", "rel err"))
    errors = []
    for (kind, p, n), r in zip(room.SENSORS, rows):
        e_ref, _, method, _ = room.direct_irradiance(p, n)
        worst = max((abs(r[6 + c] - e_ref) / e_ref for c in range(3)), key=abs)
        signed = (r[6] - e_ref) / e_ref
        errors.append(worst)
        print("%-5s %-22s %-10s %12.6f %12.6f %+9.4f%%" % (
            kind, "(%g, %g, %g)" % p, method, e_ref, r[6], 100 * signed))
    for k in ("floor", "desk", "wall"):
        ek = [e for (kind, _, _), e in zip(room.SENSORS, errors) if kind == k]
        print("  %-5s %2d sensors: max |rel err| %.4f %%, mean |rel err| %.4f %%"
              % (k, len(ek), 100 * max(ek), 100 * sum(ek) / len(ek)))
    max_err = max(errors)
    mean_err = sum(errors) / len(errors)
    print("direct vs closed form, %d sensors: max |rel err| %.4f %%, mean |rel err| %.4f %% (tolerance %.0f %%)"
          % (len(errors), 100 * max_err, 100 * mean_err, 100 * TOLERANCE))
    if tmp:
        tmp.cleanup()
    return 0 if max_err <= TOLERANCE else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
