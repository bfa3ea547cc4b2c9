#!/usr/bin/env python3
"""beamrad against Mitsuba 3 in the box rooms (issue 18 point 5).

    python3 validation/check_rooms.py [BEAMRAD] [--workdir DIR] [--csv FILE]
                                      [--rooms open,partitions,furnished]
                                      [--tight "FLAGS"] [-- OPTS]

Needs no Mitsuba: it reads the references that validation/mitsuba_box_rooms.py
wrote (validation/results/mitsuba_box_<room>_d-1.csv for the total and, where
present, _d2.csv for the direct part; committed).

1. Closed-form direct irradiance at every sensor: pi * Ke * F, F by Lambert's
   polygon formula on the part of the luminaire the sensor sees: the
   luminaire minus the shadow (seen from the sensor) of every occluding box
   (partitions, furniture; every occluder here is an axis-aligned box, its
   shadow on the luminaire's plane a convex polygon), split into convex
   pieces. Exact up to rounding.
   Mitsuba's direct-only run is compared with it (the sanity check of the
   Mitsuba setup: emitter radiance and side, sensor placement and units), and
   so is beamrad's direct light (the same room with every rho = 0).
2. Solves each room with beamrad at the default settings and at the tight
   settings (TIGHT below), compares every sensor with Mitsuba's total, and
   prints per room and sensor kind max |error|, mean |error| and the mean
   signed error, then the per-sensor table; --csv writes every reading.
   --tight "FLAGS" replaces the tight settings (e.g. to try a patch size).
OPTS go to every beamrad run (e.g. --threads 2). Exits 1 when a default
reading is off by more than 1 % (the target of issue 18; the tight target
0.3 % is reported, not enforced).
"""
import csv
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, HERE)
import box_rooms  # noqa: E402
from room import lambert_polygon_factor  # noqa: E402

RESULTS = os.path.join(HERE, "results")
DEFAULT_LIMIT = 0.01
TIGHT_LIMIT = 0.003
# The tight settings: converged to 0.05 % unshot (and 0.05 % tolerance) on elements of 0.0625 m.
# At 0.125 m the partitioned room's ceiling points 0.5 m from a partition or a wall still read
# 0.3 % off (a discretisation error: they move with the mesh, not with the seed; the ninth
# session), and at the default 0.25 m the desk's shadow edge across the bottom elements of the
# wall beside it leaves a floor point there 0.8 % low (furnished room, sensor 2).
TIGHT = ["--converge", "0.0005", "--tolerance", "0.0005", "--mesh-size", "0.0625"]
SETTINGS = [("default", []), ("tight", TIGHT)]


# --- closed-form direct -------------------------------------------------------
def occluders(room):
    """Axis-aligned boxes (x0, x1, y0, y1, z0, z1) that can shadow a sensor."""
    boxes = []
    if room == "partitions":
        boxes += [(x0, x1, 0.0, box_rooms.PARTITION_Y, 0.0, box_rooms.LZ) for x0, x1 in box_rooms.PARTITIONS]
    if room == "furnished":
        seen = {}
        for name, _, verts in box_rooms.furniture_faces():
            key = name.rsplit("_", 1)[0]
            b = seen.setdefault(key, [math.inf, -math.inf] * 3)
            for v in verts:
                for k in range(3):
                    b[2 * k] = min(b[2 * k], v[k])
                    b[2 * k + 1] = max(b[2 * k + 1], v[k])
        boxes += [tuple(b) for b in seen.values()]
    return boxes


def _clip(poly, a, b, c):
    """Sutherland-Hodgman: the part of a convex 2-D polygon with a x + b y + c >= 0."""
    out = []
    for i in range(len(poly)):
        p, q = poly[i], poly[(i + 1) % len(poly)]
        dp, dq = a * p[0] + b * p[1] + c, a * q[0] + b * q[1] + c
        if dp >= 0:
            out.append(p)
        if (dp >= 0) != (dq >= 0):
            t = dp / (dp - dq)
            out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    return out if len(out) >= 3 else []


def _hull(points):
    """Convex hull, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for pt in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], pt) <= 0:
            lower.pop()
        lower.append(pt)
    for pt in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], pt) <= 0:
            upper.pop()
        upper.append(pt)
    return lower[:-1] + upper[:-1]


def _shadow(p, box, z):
    """The shadow that a box casts from the point p on the plane of the
    luminaire (height z): the hull of its vertices projected from p, after
    cutting off the part of the box not between the two heights (which
    cannot meet a ray from p to the plane)."""
    x0, x1, y0, y1, z0, z1 = box
    z0, z1 = max(z0, p[2] + 1e-6), min(z1, z)
    if z0 >= z1:
        return []
    pts = []
    for vx in (x0, x1):
        for vy in (y0, y1):
            for vz in (z0, z1):
                t = (z - p[2]) / (vz - p[2])
                pts.append((p[0] + t * (vx - p[0]), p[1] + t * (vy - p[1])))
    return _hull(pts)


def _subtract(pieces, hole):
    """Convex pieces minus a convex polygon, as convex pieces: a piece outside
    edge k of the hole but inside edges 0..k-1."""
    out = []
    edges = []
    for i in range(len(hole)):
        (ax, ay), (bx, by) = hole[i], hole[(i + 1) % len(hole)]
        edges.append((-(by - ay), bx - ax, (by - ay) * ax - (bx - ax) * ay))  # >= 0 inside (CCW)
    for piece in pieces:
        rest = piece
        for a, b, c in edges:
            if not rest:
                break
            outside = _clip(rest, -a, -b, -c)
            if outside:
                out.append(outside)
            rest = _clip(rest, a, b, c)
    return out


def direct_factor(p, n, boxes):
    """F from the sensor (p, n) to the visible part of the luminaire: the
    luminaire minus the shadows of the boxes, as convex pieces, each by
    Lambert's formula (exact)."""
    lx0, lx1, ly0, ly1 = box_rooms.LUM
    z = box_rooms.LZ
    p = tuple(p[k] + 1e-7 * n[k] for k in range(3))
    pieces = [[(lx0, ly0), (lx1, ly0), (lx1, ly1), (lx0, ly1)]]
    if p[2] < z:
        for b in boxes:
            hole = _shadow(p, b, z)
            if hole:
                pieces = _subtract(pieces, hole)
    return sum(lambert_polygon_factor(p, n, [(x, y, z) for x, y in piece]) for piece in pieces)


def closed_form_direct(room):
    boxes = occluders(room)
    return [math.pi * box_rooms.KE * direct_factor(p, n, boxes) for _, p, n in box_rooms.room_sensors(room)]


# --- files --------------------------------------------------------------------
def read_mitsuba(path, room):
    rows = list(csv.DictReader(l for l in open(path) if not l.startswith("#")))
    sensors = box_rooms.room_sensors(room)
    if len(rows) != len(sensors):
        raise SystemExit("%s: %d sensors, box_rooms.py has %d for %s" % (path, len(rows), len(sensors), room))
    for r, (_, p, _) in zip(rows, sensors):
        if any(abs(float(r[k]) - c) > 1e-9 for k, c in zip("xyz", p)):
            raise SystemExit("%s: sensor at %s,%s,%s, box_rooms.py has %r" % (path, r["x"], r["y"], r["z"], p))
    return [(float(r["E"]), float(r["E_stderr_rel"]), int(r["spp_total"])) for r in rows]


def read_tracer(path, room):
    """The second reference (validation/box_tracer.py), where it was computed: sensor index ->
    (E, relative stderr, walks). The tracer measures some sensors only."""
    if not os.path.exists(path):
        return {}
    sensors = box_rooms.room_sensors(room)
    out = {}
    for r in csv.DictReader(l for l in open(path) if not l.startswith("#")):
        p = tuple(float(r[k]) for k in "xyz")
        n = tuple(float(r[k]) for k in ("nx", "ny", "nz"))
        match = [i for i, (_, q, m) in enumerate(sensors)
                 if all(abs(a - b) < 1e-9 for a, b in zip(p + n, tuple(q) + tuple(m)))]
        if len(match) != 1:
            raise SystemExit("%s: sensor at %s is not one of room %s's" % (path, p, room))
        out[match[0]] = (float(r["E"]), float(r["E_stderr_rel"]), int(r["paths"]))
    return out


def write_black(workdir, room):
    """The room with every reflectance 0: beamrad's reading is its direct light."""
    src = open(os.path.join(workdir, room + ".mtl")).read().splitlines()
    with open(os.path.join(workdir, room + "_black.mtl"), "w") as f:
        f.write("\n".join("Kd 0 0 0" if l.startswith("Kd") else l for l in src) + "\n")
    obj = open(os.path.join(workdir, room + ".obj")).read()
    with open(os.path.join(workdir, room + "_black.obj"), "w") as f:
        f.write(obj.replace("mtllib %s.mtl" % room, "mtllib %s_black.mtl" % room))


def solve(beamrad, workdir, room, obj, name, flags, extra):
    out = os.path.join(workdir, "%s-%s.csv" % (obj, name))
    cmd = [beamrad, "solve", os.path.join(workdir, obj + ".obj"), "-q", "--sensors",
           os.path.join(workdir, box_rooms.sensors_file(room)), "--sensors-out", out,
           "--stats", os.path.join(workdir, "%s-%s.json" % (obj, name)),
           "-o", os.path.join(workdir, "%s-%s.vtp" % (obj, name))] + flags + extra
    sys.stderr.write("$ %s\n" % " ".join(cmd))
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    rows = list(csv.DictReader(open(out)))
    # worst RGB channel is the same as the mean here: the rooms are grey
    return [sum(float(r[c]) for c in ("E_r", "E_g", "E_b")) / 3 for r in rows]


# The mirror symmetries of each room's geometry (box_rooms.py): (mirror x about LX/2, mirror y
# about LY/2). The open room has both, the partitioned one only x (its partitions are symmetric
# about x = 5 but end at y = 4), the furnished one none.
MIRRORS = {"open": [(True, False), (False, True), (True, True)], "partitions": [(True, False)]}


def mirror_averaged(room, sensors, ref):
    """The reference at each sensor as the sample-weighted mean of Mitsuba's independent estimates
    at the sensor and at its images under the room's symmetries (the same irradiance, exactly):
    [(E, stderr_rel, images)]. Where a room has no symmetry, the reference itself."""
    index = {}
    for i, (_, p, n) in enumerate(sensors):
        index[tuple(round(c, 6) for c in tuple(p) + tuple(n))] = i
    out = []
    for i, (_, p, n) in enumerate(sensors):
        images = [i]
        for mx, my in MIRRORS.get(room, []):
            q = (box_rooms.LX - p[0] if mx else p[0], box_rooms.LY - p[1] if my else p[1], p[2])
            m = (-n[0] if mx else n[0], -n[1] if my else n[1], n[2])
            j = index.get(tuple(round(c + 0.0, 6) for c in q + m))
            if j is not None and j not in images:
                images.append(j)
        w = [float(ref[j][2]) for j in images]
        e = sum(ref[j][0] * wj for j, wj in zip(images, w)) / sum(w)
        se = math.sqrt(sum((wj * ref[j][1] * ref[j][0]) ** 2 for j, wj in zip(images, w))) / sum(w) / e
        out.append((e, se, len(images)))
    return out


def _stats(errs):
    return (100 * max(map(abs, errs)), 100 * sum(map(abs, errs)) / len(errs), 100 * sum(errs) / len(errs))


def main(argv):
    args = list(argv[1:])
    extra = []
    if "--" in args:
        extra = args[args.index("--") + 1:]
        args = args[:args.index("--")]
    beamrad, workdir, csv_out, rooms = "build/apps/beamrad", None, None, list(box_rooms.ROOMS)
    while args:
        a = args.pop(0)
        if a == "--workdir":
            workdir = args.pop(0)
        elif a == "--csv":
            csv_out = args.pop(0)
        elif a == "--rooms":
            rooms = args.pop(0).split(",")
        elif a == "--tight":
            SETTINGS[1] = ("tight", args.pop(0).split())
        else:
            beamrad = a
    workdir = workdir or tempfile.mkdtemp(prefix="beamrad-rooms-")
    os.makedirs(workdir, exist_ok=True)
    box_rooms.main(["box_rooms.py", workdir])
    failed = False
    all_rows = []
    summary = []
    for room in rooms:
        sensors = box_rooms.room_sensors(room)
        kinds = [k for k, _, _ in sensors]
        ref = read_mitsuba(os.path.join(RESULTS, "mitsuba_box_%s_d-1.csv" % room), room)
        direct = closed_form_direct(room)
        print("\n### %s room (%d sensors)\n" % (room, len(sensors)))
        d2 = os.path.join(RESULTS, "mitsuba_box_%s_d2.csv" % room)
        write_black(workdir, room)
        bdirect = solve(beamrad, workdir, room, room + "_black", "default", [], extra)
        checks = [("beamrad, every rho = 0 (default settings)", [(e, 0.0, 0) for e in bdirect])]
        if os.path.exists(d2):
            checks.insert(0, ("Mitsuba max_depth 2", read_mitsuba(d2, room)))
        print("| direct light vs closed form | lit sensors | max abs. rel. error | mean signed | "
              "RMS z | max abs. z | unlit sensors: max E |")
        print("|---|---|---|---|---|---|---|")
        for label, rows in checks:
            lit = [(r, d) for r, d in zip(rows, direct) if d > 0]
            errs = [r[0] / d - 1 for r, d in lit]
            zs = [e / r[1] for e, (r, _) in zip(errs, lit) if r[1] > 0]
            unlit = [r[0] for r, d in zip(rows, direct) if d == 0]
            print("| %s | %d | %.3f %% | %+.4f %% | %s | %s | %s |" % (
                label, len(lit), 100 * max(map(abs, errs)), 100 * sum(errs) / len(errs),
                "%.2f" % math.sqrt(sum(z * z for z in zs) / len(zs)) if zs else "–",
                "%.2f" % max(map(abs, zs)) if zs else "–",
                "%.2g W/m² (%d)" % (max(unlit), len(unlit)) if unlit else "–"))
        runs = {name: solve(beamrad, workdir, room, room, name, flags, extra) for name, flags in SETTINGS}
        errs = {name: [b / r[0] - 1 for b, r in zip(runs[name], ref)] for name, _ in SETTINGS}
        se = [r[1] for r in ref]
        print("\n| kind | sensors | Mitsuba stderr | default max / mean / signed | tight max / mean / signed |")
        print("|---|---|---|---|---|")
        for kind in ["all"] + list(dict.fromkeys(kinds)):
            idx = [i for i, k in enumerate(kinds) if kind in ("all", k)]
            cells = []
            for name, _ in SETTINGS:
                cells.append("%.2f / %.2f / %+.2f %%" % _stats([errs[name][i] for i in idx]))
            print("| %s | %d | %.2f – %.2f %% | %s |" % (
                "**all**" if kind == "all" else kind, len(idx), 100 * min(se[i] for i in idx),
                100 * max(se[i] for i in idx), " | ".join(cells)))
        if room in MIRRORS:
            # The references' own noise is not small beside the tight target (stderr up to 0.37 %
            # before the eighth session's refinement, 0.11 % after): the same errors against the
            # mirror-averaged reference, for information (the pass/fail verdicts stay those
            # against each sensor's own reference).
            sym = mirror_averaged(room, sensors, ref)
            print("\n| reference | stderr | default max / mean / signed | tight max / mean / signed "
                  "| tight: within %.1f %% |" % (100 * TIGHT_LIMIT))
            print("|---|---|---|---|---|")
            for label, r in (("Mitsuba at the sensor", ref),
                             ("Mitsuba, mean over the sensor and its mirror images", sym)):
                e = {name: [b / x[0] - 1 for b, x in zip(runs[name], r)] for name, _ in SETTINGS}
                print("| %s | %.2f – %.2f %% | %s | %d of %d |" % (
                    label, 100 * min(x[1] for x in r), 100 * max(x[1] for x in r),
                    " | ".join("%.2f / %.2f / %+.2f %%" % _stats(e[name]) for name, _ in SETTINGS),
                    sum(abs(v) <= TIGHT_LIMIT for v in e["tight"]), len(r)))
            e_sym = [b / x[0] - 1 for b, x in zip(runs["tight"], sym)]
            summary.append("%-10s tight against the mirror-averaged reference: max %.2f %%, %d of %d "
                           "within %.1f %% (for information)" % (
                               room, 100 * max(map(abs, e_sym)),
                               sum(abs(v) <= TIGHT_LIMIT for v in e_sym), len(e_sym),
                               100 * TIGHT_LIMIT))
        tracer = read_tracer(os.path.join(RESULTS, "tracer_box_%s.csv" % room), room)
        if tracer:
            # The second reference: closed-form direct plus an indirect part path-traced in double
            # precision by validation/box_tracer.py (nothing shared with Mitsuba), for the sensors
            # it measured. z = (tracer - Mitsuba) / the two standard errors combined.
            print("\n| second reference (box_tracer.py) | sensors | tracer / Mitsuba − 1: max / mean signed | "
                  "RMS z, max abs. z | default vs tracer: max / mean / signed | tight vs tracer: max / mean / signed |")
            print("|---|---|---|---|---|---|")
            idx = sorted(tracer)
            d = [tracer[i][0] / ref[i][0] - 1 for i in idx]
            z = [(tracer[i][0] - ref[i][0]) / math.hypot(tracer[i][0] * tracer[i][1], ref[i][0] * ref[i][1])
                 for i in idx]
            cells = ["%.2f / %.2f / %+.2f %%" % _stats([runs[name][i] / tracer[i][0] - 1 for i in idx])
                     for name, _ in SETTINGS]
            print("| walks %d – %d, stderr %.3f – %.3f %% | %d | %.3f / %+.3f %% | %.2f, %.2f | %s |" % (
                min(tracer[i][2] for i in idx), max(tracer[i][2] for i in idx),
                100 * min(tracer[i][1] for i in idx), 100 * max(tracer[i][1] for i in idx), len(idx),
                100 * max(map(abs, d)), 100 * sum(d) / len(d), math.sqrt(sum(v * v for v in z) / len(z)),
                max(map(abs, z)), " | ".join(cells)))
            e_tr = [runs["tight"][i] / tracer[i][0] - 1 for i in idx]
            summary.append("%-10s tight against the second reference (%d sensors): max %.2f %%, %d of %d "
                           "within %.1f %% (for information)" % (
                               room, len(idx), 100 * max(map(abs, e_tr)),
                               sum(abs(v) <= TIGHT_LIMIT for v in e_tr), len(e_tr), 100 * TIGHT_LIMIT))
        for name, _ in SETTINGS:
            mx, mean, signed = _stats(errs[name])
            worst = max(range(len(sensors)), key=lambda i: abs(errs[name][i]))
            limit = DEFAULT_LIMIT if name == "default" else TIGHT_LIMIT
            ok = mx <= 100 * limit
            summary.append("%-10s %-7s max %.2f %% (sensor %d %s at %s), mean %.2f %%, signed %+.2f %%: %s"
                           % (room, name, mx, worst, kinds[worst], sensors[worst][1], mean, signed,
                              "within %.1f %%" % (100 * limit) if ok else "OVER %.1f %%" % (100 * limit)))
            if name == "default" and not ok:
                failed = True
        print("\n| # | kind | position | Mitsuba E W/m² | stderr | closed-form direct | default | err | tight | err |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for i, (kind, p, n) in enumerate(sensors):
            print("| %d | %s | (%g, %g, %g) | %.4f | %.2f %% | %.4f | %.4f | %+.2f %% | %.4f | %+.2f %% |" % (
                i, kind, p[0], p[1], p[2], ref[i][0], 100 * ref[i][1], direct[i], runs["default"][i],
                100 * errs["default"][i], runs["tight"][i], 100 * errs["tight"][i]))
            all_rows.append([room, i, kind] + list(p) + list(n) + [
                "%.6g" % ref[i][0], "%.3g" % ref[i][1], ref[i][2], "%.6g" % direct[i], "%.6g" % bdirect[i],
                "%.6g" % runs["default"][i], "%.5f" % errs["default"][i],
                "%.6g" % runs["tight"][i], "%.5f" % errs["tight"][i]])
    if csv_out:
        with open(csv_out, "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(["room", "sensor", "kind", "x", "y", "z", "nx", "ny", "nz", "E_mitsuba",
                        "stderr_rel", "spp", "E_direct_closed_form", "E_direct_beamrad", "E_default",
                        "err_default", "E_tight", "err_tight"])
            w.writerows(all_rows)
    print("\nTight settings: %s" % " ".join(SETTINGS[1][1]))
    print("\n".join(summary))
    print("check_rooms.py: %s (work files in %s)" % ("FAIL" if failed else "PASS", workdir))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
