#!/usr/bin/env python3
"""Mitsuba 3 references for the box rooms of validation/box_rooms.py (OPTIONAL,
not part of CI; issue 18 point 5).

    python3 -m venv /tmp/mtsvenv && /tmp/mtsvenv/bin/pip install mitsuba numpy
    nice -n 19 /tmp/mtsvenv/bin/python validation/mitsuba_box_rooms.py OUTDIR
        [--room open|partitions|furnished] [--spp N] [--passes 16]
        [--max-depth D] [--jobs 2] [--sensors i,j,...] [--out FILE]
    ... --refine FILE --target-stderr T [--seed-base B]

--refine FILE (a CSV this script wrote) measures again, with seeds of
--seed-base B (default 1: different from the first run's), every sensor of
FILE whose relative standard error is above T, with the samples that bring
it to T, and writes FILE back with the two independent estimates combined
(weighted by their samples: the mean of all samples, its standard error from
both), spp_total the sum.

The geometry is read from the OBJ/MTL files that box_rooms.py writes and
beamrad reads (every face, its material's Kd as the reflectance of a one-sided
`diffuse` BSDF, Ke as the radiance of an `area` emitter whose BSDF is black).
beamrad cuts the flush luminaire out of the ceiling quad (surface_cuts.h); so
does this script (an axis-aligned emitter rectangle lying inside a coplanar
face is cut out of it, leaving up to four rectangles), otherwise the two
coplanar faces would fight over every ray.

Each sensor is measured as the radiance of a white (rho = 1) Lambertian disk
of radius 1 mm centred 0.1 mm in front of the sensor's surface, facing the
sensor normal, seen by a perspective camera (1 x 1 pixel, fov 0.5 deg, 5 cm
away on the normal, its footprint 0.44 mm across). A rho = 1 Lambertian
surface reflects L = E / pi of the irradiance E it receives, so E = pi * L.
Unlike an `irradiancemeter`, which finds the luminaire only by hitting it with
cosine-weighted rays, the `path` integrator samples the luminaire from the
disk (next-event estimation with MIS), so the direct part has little noise even
for the small 0.6 x 0.6 m luminaire seen from 6 m. max_depth -1 (unbounded,
Russian roulette from depth 5, unbiased) gives the total irradiance;
max_depth 2 (camera -> disk -> luminaire; Mitsuba counts the camera ray as
the first segment) gives the direct irradiance only, which check_rooms.py
compares with the closed form.

Each sensor is rendered in K passes of N samples with distinct seeds; the
reference is the mean of the passes, and the relative standard error of the
mean (std of the passes / sqrt(K) / mean) is written beside it: measured, not
assumed.

Writes OUTDIR/mitsuba_box_<room>_d<D>.csv (or --out):
    x,y,z,nx,ny,nz,kind,E,E_stderr_rel,spp_total
E in W/m^2 (the rooms are grey; the mean of Mitsuba's RGB channels, which
share the paths).
"""
import argparse
import math
import multiprocessing
import os
import sys
import tempfile
import time

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import box_rooms  # noqa: E402

try:
    import mitsuba as mi
except ImportError:
    sys.stderr.write("mitsuba_box_rooms.py: mitsuba is not installed (pip install mitsuba)\n")
    sys.exit(3)

DISK_RADIUS = 1e-3
DISK_OFFSET = 1e-4
CAMERA_DISTANCE = 0.05
CAMERA_FOV = 0.5


def read_obj(obj_path):
    """[(material, [vertices])] and {material: (Kd, Ke)} from the OBJ/MTL."""
    verts, faces, mat = [], [], None
    mtl = {}
    base = os.path.dirname(obj_path)
    for line in open(obj_path):
        t = line.split()
        if not t or t[0].startswith("#"):
            continue
        if t[0] == "v":
            verts.append(tuple(float(c) for c in t[1:4]))
        elif t[0] == "f":
            faces.append((mat, [verts[int(i.split("/")[0]) - 1] for i in t[1:]]))
        elif t[0] == "usemtl":
            mat = t[1]
        elif t[0] == "mtllib":
            cur = None
            for l2 in open(os.path.join(base, t[1])):
                u = l2.split()
                if not u or u[0].startswith("#"):
                    continue
                if u[0] == "newmtl":
                    cur = u[1]
                    mtl[cur] = [0.0, 0.0]
                elif u[0] in ("Kd", "Ke"):
                    vals = [float(c) for c in u[1:4]]
                    if max(vals) - min(vals) > 1e-12:
                        raise SystemExit("%s: material %s is not grey" % (t[1], cur))
                    mtl[cur][0 if u[0] == "Kd" else 1] = vals[0]
    return faces, mtl


def _rect(face):
    """(axis, coordinate, (lo_u, hi_u, lo_v, hi_v)) of an axis-aligned
    rectangle, or None."""
    for ax in range(3):
        if all(abs(v[ax] - face[0][ax]) < 1e-9 for v in face):
            u, w = [k for k in range(3) if k != ax]
            us = sorted({round(v[u], 9) for v in face})
            ws = sorted({round(v[w], 9) for v in face})
            if len(face) == 4 and len(us) == 2 and len(ws) == 2:
                return ax, face[0][ax], (us[0], us[1], ws[0], ws[1])
    return None


def _normal(face):
    a, b, c = face[0], face[1], face[2]
    e1 = [b[k] - a[k] for k in range(3)]
    e2 = [c[k] - a[k] for k in range(3)]
    return [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]]


def cut_emitters(faces, mtl):
    """Cuts every emitter rectangle out of the coplanar, same-facing face that
    contains it (the ceiling around the flush luminaire)."""
    emitters = [f for m, f in faces if mtl[m][1] > 0]
    out = []
    for m, face in faces:
        r = _rect(face)
        hole = None
        if mtl[m][1] == 0 and r is not None:
            for e in emitters:
                re = _rect(e)
                if re and re[0] == r[0] and abs(re[1] - r[1]) < 1e-9 \
                        and _normal(e)[r[0]] * _normal(face)[r[0]] > 0:
                    (a0, a1, b0, b1), (c0, c1, d0, d1) = r[2], re[2]
                    if a0 <= c0 and c1 <= a1 and b0 <= d0 and d1 <= b1:
                        hole = re[2]
        if hole is None:
            out.append((m, face))
            continue
        ax, c = r[0], r[1]
        u, w = [k for k in range(3) if k != ax]
        (a0, a1, b0, b1), (c0, c1, d0, d1) = r[2], hole
        pieces = [(a0, c0, b0, b1), (c1, a1, b0, b1), (c0, c1, b0, d0), (c0, c1, d1, b1)]
        flip = _normal(face)[ax] < 0
        for (p0, p1, q0, q1) in pieces:
            if p1 - p0 < 1e-9 or q1 - q0 < 1e-9:
                continue
            quad = []
            for (pu, pw) in ((p0, q0), (p1, q0), (p1, q1), (p0, q1)):
                v = [0.0, 0.0, 0.0]
                v[ax], v[u], v[w] = c, pu, pw
                quad.append(tuple(v))
            if (_normal(quad)[ax] < 0) != flip:
                quad.reverse()
            out.append((m, quad))
    return out


def write_mesh_obj(path, faces):
    # Fan triangles of convex faces, the OBJ's winding: the same front side.
    with open(path, "w") as f:
        n = 1
        for face in faces:
            for v in face:
                f.write("v %.9g %.9g %.9g\n" % v)
            for k in range(1, len(face) - 1):
                f.write("f %d %d %d\n" % (n, n + k, n + k + 1))
            n += len(face)


def build_scene(tmpdir, room, max_depth):
    box_rooms.main(["box_rooms.py", tmpdir])
    faces, mtl = read_obj(os.path.join(tmpdir, room + ".obj"))
    faces = cut_emitters(faces, mtl)
    scene = {"type": "scene", "integrator": {"type": "path", "max_depth": max_depth}}
    for m in sorted({m for m, _ in faces}):
        path = os.path.join(tmpdir, "mts_%s.obj" % m)
        write_mesh_obj(path, [f for mm, f in faces if mm == m])
        kd, ke = mtl[m]
        shape = {"type": "obj", "filename": path, "face_normals": True,
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [kd] * 3}}}
        if ke > 0:
            shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": [ke] * 3}}
        scene["mat_" + m] = shape
    for i, (_, p, n) in enumerate(box_rooms.room_sensors(room)):
        centre = [p[k] + DISK_OFFSET * n[k] for k in range(3)]
        up = [0, 0, 1] if abs(n[2]) < 0.5 else [0, 1, 0]
        disk_to_world = mi.ScalarTransform4f().look_at(
            origin=centre, target=[centre[k] + n[k] for k in range(3)], up=up) \
            @ mi.ScalarTransform4f().scale([DISK_RADIUS, DISK_RADIUS, 1.0])
        scene["disk_%03d" % i] = {
            "type": "disk", "to_world": disk_to_world,
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [1.0, 1.0, 1.0]}}}
        eye = [p[k] + CAMERA_DISTANCE * n[k] for k in range(3)]
        scene["camera_%03d" % i] = {
            "type": "perspective", "fov": CAMERA_FOV, "near_clip": 1e-3, "far_clip": 1.0,
            "to_world": mi.ScalarTransform4f().look_at(origin=eye, target=list(p), up=up),
            # (distinct seeds keep Mitsuba's parser from merging the cameras)
            "sampler": {"type": "independent", "sample_count": 1, "seed": i},
            "film": {"type": "hdrfilm", "width": 1, "height": 1, "pixel_format": "rgb",
                     "rfilter": {"type": "box"}}}
    return mi.load_dict(scene)


def _floats(v):
    import numpy as np
    return [float(x) for x in np.array(v, dtype=float).reshape(-1)]


def cameras_by_index(scene, room):
    """Sensor index -> Mitsuba camera, found through each camera's position."""
    found = {}
    sensors = box_rooms.room_sensors(room)
    for cam in scene.sensors():
        o = _floats(cam.world_transform() @ mi.ScalarPoint3f(0, 0, 0)) \
            if hasattr(cam.world_transform(), "__matmul__") else None
        for i, (_, p, n) in enumerate(sensors):
            if o is not None and all(abs(o[k] - (p[k] + CAMERA_DISTANCE * n[k])) < 1e-5 for k in range(3)):
                found[i] = cam
    if len(found) != len(sensors):
        raise SystemExit("found %d of %d cameras in the Mitsuba scene" % (len(found), len(sensors)))
    return found


_WORKER = {}


def _init_worker(variant, room, max_depth):
    mi.set_variant(variant)
    with tempfile.TemporaryDirectory() as tmp:
        scene = build_scene(tmp, room, max_depth)
    _WORKER["scene"] = scene
    _WORKER["cameras"] = cameras_by_index(scene, room)


def _measure(task):
    i, spp, passes_wanted, seed_base = task
    scene, cams = _WORKER["scene"], _WORKER["cameras"]
    vals = []
    for k in range(passes_wanted):
        img = mi.render(scene, sensor=cams[i], spp=spp, seed=100000 * i + 1000 * seed_base + k + 1)
        rgb = [float(x) for x in mi.TensorXf(img).numpy().reshape(-1)[:3]]
        vals.append(math.pi * sum(rgb) / 3)
    m = sum(vals) / len(vals)
    var = sum((x - m) ** 2 for x in vals) / (len(vals) - 1)
    se_rel = math.sqrt(var / len(vals)) / m if m > 0 else (0.0 if var == 0 else float("inf"))
    return i, m, se_rel, len(vals) * spp


def refine(args):
    lines = open(args.refine).read().splitlines()
    comments = [l for l in lines if l.startswith("#")]
    header = [l for l in lines if not l.startswith("#")][0]
    rows = [l.split(",") for l in lines if not l.startswith("#")][1:]
    room = args.room
    sensors = box_rooms.room_sensors(room)
    if len(rows) != len(sensors):
        raise SystemExit("%s: %d rows, room %s has %d sensors" % (args.refine, len(rows), room, len(sensors)))
    seed_base = 1 if args.seed_base is None else args.seed_base
    tasks = []
    for i, r in enumerate(rows):
        se, n1 = float(r[8]), int(r[9])
        if se > args.target_stderr:
            n2 = n1 * ((se / args.target_stderr) ** 2 - 1)
            tasks.append((i, int(math.ceil(n2 / args.passes)), args.passes, seed_base))
    tasks.sort(key=lambda t: -t[1])
    t0 = time.time()
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(args.jobs, initializer=_init_worker, initargs=(args.variant, room, args.max_depth)) as pool:
        for i, mean, se_rel, n in pool.imap_unordered(_measure, tasks):
            e1, se1, n1 = float(rows[i][7]), float(rows[i][8]), int(rows[i][9])
            e = (n1 * e1 + n * mean) / (n1 + n)
            se_abs = math.sqrt((n1 * se1 * e1) ** 2 + (n * se_rel * mean) ** 2) / (n1 + n)
            rows[i][7:10] = ["%.9g" % e, "%.3g" % (se_abs / e), "%d" % (n1 + n)]
            sys.stderr.write("%s sensor %2d %-16s E %.6f -> %.6f  stderr %.3f -> %.3f %%  %d spp  %.0f s\n"
                             % (room, i, sensors[i][0], e1, e, 100 * se1, 100 * se_abs / e, n1 + n,
                                time.time() - t0))
    with open(args.refine, "w") as f:
        f.write("\n".join(comments) + "\n")
        f.write("# refined: %d sensors above stderr %g measured again with seed base %d, %.0f s with %d jobs\n"
                % (len(tasks), args.target_stderr, seed_base, time.time() - t0, args.jobs))
        f.write(header + "\n")
        for r in rows:
            f.write(",".join(r) + "\n")
    print("mitsuba_box_rooms.py: refined %d sensors of %s (%.0f s)" % (len(tasks), args.refine, time.time() - t0))
    return 0


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("--room", default="open", choices=box_rooms.ROOMS)
    ap.add_argument("--spp", type=int, default=262144, help="samples per sensor and pass (default 262144)")
    ap.add_argument("--passes", type=int, default=16, help="passes per sensor (default 16)")
    ap.add_argument("--max-depth", type=int, default=-1)
    ap.add_argument("--variant", default="scalar_rgb")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--sensors", default="", help="comma-separated sensor indices (default: all)")
    ap.add_argument("--out", default="")
    ap.add_argument("--refine", default="", help="a CSV of this script to refine (see above)")
    ap.add_argument("--target-stderr", type=float, default=0.002)
    ap.add_argument("--seed-base", type=int, default=None)
    args = ap.parse_args(argv[1:])
    if args.refine:
        return refine(args)

    os.makedirs(args.outdir, exist_ok=True)
    out = args.out or os.path.join(args.outdir, "mitsuba_box_%s_d%d.csv" % (args.room, args.max_depth))
    sensors = box_rooms.room_sensors(args.room)
    indices = [int(s) for s in args.sensors.split(",")] if args.sensors else list(range(len(sensors)))
    tasks = [(i, args.spp, args.passes, args.seed_base or 0) for i in indices]
    t0 = time.time()
    results = {}
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(args.jobs, initializer=_init_worker, initargs=(args.variant, args.room, args.max_depth)) as pool:
        for i, mean, se_rel, n in pool.imap_unordered(_measure, tasks):
            results[i] = (mean, se_rel, n)
            sys.stderr.write("%s sensor %2d %-16s E = %.6f  stderr %.3f %%  %d spp  %.0f s\n"
                             % (args.room, i, sensors[i][0], mean, 100 * se_rel, n, time.time() - t0))
    with open(out, "w") as f:
        f.write("# mitsuba %s %s, box room %s, path max_depth %d, %d passes x %d spp per sensor, "
                "white disk seen by a camera (validation/mitsuba_box_rooms.py), %.0f s with %d jobs\n"
                % (mi.__version__, args.variant, args.room, args.max_depth, args.passes, args.spp,
                   time.time() - t0, args.jobs))
        f.write("x,y,z,nx,ny,nz,kind,E,E_stderr_rel,spp_total\n")
        for i in indices:
            kind, p, n = sensors[i]
            e, se, spp_total = results[i]
            f.write("%s,%s,%.9g,%.3g,%d\n" % (",".join("%g" % c for c in tuple(p) + tuple(n)), kind, e, se,
                                             spp_total))
    print("mitsuba_box_rooms.py: wrote %s (%.0f s)" % (out, time.time() - t0))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
