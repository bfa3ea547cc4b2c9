#!/usr/bin/env python3
"""A second, independent reference for the box rooms (OPTIONAL, not part of CI; issue 18
point 5): the closed-form direct light plus an indirect part path-traced in double precision.

    /tmp/mtsvenv/bin/python validation/box_tracer.py OUTDIR [--room open|partitions|furnished]
        [--paths N] [--batches 16] [--sensors i,j,...] [--seed S] [--out FILE]

Needs numpy (the Mitsuba virtual environment of mitsuba_box_rooms.py has it), nothing else:
no Mitsuba, no beamrad. Every face of these rooms is an axis-aligned rectangle
(validation/box_rooms.py), so the tracer intersects them exactly, in double precision,
without triangles or ray offsets that matter (origins 1e-9 m off their face).

What it estimates, for a sensor at x with normal n:
    E(x) = E_direct(x) + E_indirect(x)
E_direct is the closed form of check_rooms.py (Lambert's formula on the part of the luminaire
x sees). E_indirect = ∫ L_r(y(ω)) cos θ dω, L_r the radiance the surfaces reflect
(ρ(y)/π · E(y), the luminaire reflecting nothing), estimated by an analog random walk:
cosine-weighted directions (pdf cos θ / π, so each step scores ρ(y) · E_direct(y)), the walk
going on from y with probability ρ(y) (Russian roulette with the reflectance itself: unbiased,
every score weighted 1), E_direct(y) by one shadow ray to a uniform point of the luminaire
(next-event estimation: E_direct(y) = A · Ke · cos θ_y cos θ_l / r² · V). A ray that reaches a
face's back is lost, as beamrad's one-sided faces lose it. Each sensor is estimated in
--batches independent batches of --paths / --batches walks (seeded from --seed and the sensor
index: deterministic); the reference is their mean, its relative standard error the spread of
the batch means over √batches, of the total E.

Unlike mitsuba_box_rooms.py, nothing here is shared with a renderer: the geometry, the
sampling and the precision are its own, so where the two references disagree by more than
their standard errors, one of them has a systematic error (VALIDATION.md, "Two references").

Writes OUTDIR/tracer_box_<room>.csv (or --out):
    x,y,z,nx,ny,nz,kind,E,E_stderr_rel,paths,E_direct,E_indirect
E in W/m².
"""
import argparse
import math
import os
import sys
import time

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import box_rooms  # noqa: E402

try:
    import numpy as np
except ImportError:
    sys.stderr.write("box_tracer.py: numpy is not installed (pip install numpy)\n")
    sys.exit(3)


def _newell(p):
    n = [0.0, 0.0, 0.0]
    for i in range(len(p)):
        a, b = p[i], p[(i + 1) % len(p)]
        n[0] += (a[1] - b[1]) * (a[2] + b[2])
        n[1] += (a[2] - b[2]) * (a[0] + b[0])
        n[2] += (a[0] - b[0]) * (a[1] + b[1])
    return n


class Faces:
    """The room's faces as axis-aligned rectangles: plane axis, plane value, the front's
    direction (+1 / -1 along the axis), bounds on the other two axes, reflectance."""

    def __init__(self, room):
        faces = box_rooms.room_faces(room == "partitions")
        if room == "furnished":
            faces += box_rooms.furniture_faces()
        rho = dict(box_rooms.RHO)
        rho.update(box_rooms.RHO_FURNITURE)
        rho["luminaire"] = 0.0
        rows = []
        for name, mat, verts in faces:
            n = _newell(verts)
            axis = max(range(3), key=lambda k: abs(n[k]))
            others = [k for k in range(3) if k != axis]
            if any(abs(n[k]) > 1e-12 * abs(n[axis]) for k in others):
                raise SystemExit("box_tracer.py: face %s is not axis-aligned" % name)
            lo = [min(v[k] for v in verts) for k in others]
            hi = [max(v[k] for v in verts) for k in others]
            rows.append((axis, verts[0][axis], 1.0 if n[axis] > 0 else -1.0, others[0], lo[0],
                         hi[0], others[1], lo[1], hi[1], rho[mat], mat == "luminaire"))
        self.axis = np.array([r[0] for r in rows])
        self.value = np.array([r[1] for r in rows])
        self.sign = np.array([r[2] for r in rows])
        self.u = np.array([r[3] for r in rows])
        self.ulo = np.array([r[4] for r in rows])
        self.uhi = np.array([r[5] for r in rows])
        self.v = np.array([r[6] for r in rows])
        self.vlo = np.array([r[7] for r in rows])
        self.vhi = np.array([r[8] for r in rows])
        self.rho = np.array([r[9] for r in rows])
        self.emitter = np.array([r[10] for r in rows])
        # The luminaire lies inside the ceiling quad (box_rooms.py); a hit in its rectangle is
        # the luminaire's: it is tested first and wins ties.
        order = np.argsort(~self.emitter, kind="stable")
        for name in ("axis", "value", "sign", "u", "ulo", "uhi", "v", "vlo", "vhi", "rho", "emitter"):
            setattr(self, name, getattr(self, name)[order])

    def nearest(self, o, d, t_max=None):
        """Per ray: the nearest face hit with t > 0 (index, or -1) and its t; with t_max, any
        hit with 0 < t < t_max counts (shadow rays: returns a boolean mask of blocked rays)."""
        n = o.shape[0]
        best_t = np.full(n, np.inf)
        best_f = np.full(n, -1)
        blocked = np.zeros(n, dtype=bool)
        for f in range(len(self.axis)):
            a = self.axis[f]
            da = d[:, a]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (self.value[f] - o[:, a]) / da
            ok = (t > 1e-12) & np.isfinite(t)
            pu = o[:, self.u[f]] + t * d[:, self.u[f]]
            pv = o[:, self.v[f]] + t * d[:, self.v[f]]
            ok &= (pu >= self.ulo[f]) & (pu <= self.uhi[f]) & (pv >= self.vlo[f]) & (pv <= self.vhi[f])
            if t_max is not None:
                blocked |= ok & (t < t_max)
                continue
            better = ok & (t < best_t * (1 - 1e-12))
            best_t[better] = t[better]
            best_f[better] = f
        return blocked if t_max is not None else (best_f, best_t)


def cosine_directions(normal, rng, count):
    """Cosine-weighted directions about unit normals (count x 3 arrays)."""
    u1, u2 = rng.random(count), rng.random(count)
    r, phi = np.sqrt(u1), 2 * math.pi * u2
    local = np.stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(np.maximum(0.0, 1 - u1))], axis=1)
    # A frame per normal (Duff et al. 2017, "Building an orthonormal basis, revisited").
    nx, ny, nz = normal[:, 0], normal[:, 1], normal[:, 2]
    s = np.where(nz >= 0, 1.0, -1.0)
    a = -1.0 / (s + nz)
    b = nx * ny * a
    t1 = np.stack([1 + s * nx * nx * a, s * b, -s * nx], axis=1)
    t2 = np.stack([b, s + ny * ny * a, -ny], axis=1)
    return local[:, :1] * t1 + local[:, 1:2] * t2 + local[:, 2:] * normal


def direct_nee(faces, y, n, rng):
    """E_direct at points y (normals n) by one shadow ray each to a uniform luminaire point."""
    x0, x1, y0, y1 = box_rooms.LUM
    k = y.shape[0]
    l = np.stack([x0 + (x1 - x0) * rng.random(k), y0 + (y1 - y0) * rng.random(k),
                  np.full(k, box_rooms.LZ)], axis=1)
    d = l - y
    r2 = (d * d).sum(1)
    r = np.sqrt(r2)
    cos_y = (d * n).sum(1) / r
    cos_l = d[:, 2] / r  # the luminaire faces -z: cos at it is +d_z / r
    e = (x1 - x0) * (y1 - y0) * box_rooms.KE * np.where((cos_y > 0) & (cos_l > 0), cos_y * cos_l / r2, 0.0)
    live = e > 0
    if live.any():
        blocked = faces.nearest(y[live], d[live], t_max=1 - 1e-9)
        e_live = e[live]
        e_live[blocked] = 0.0
        e[live] = e_live
    return e


def indirect_walks(faces, x, normal, rng, paths):
    """Scores of `paths` analog walks from x (module comment): their mean is E_indirect(x)."""
    o = np.repeat(x[None, :] + 1e-9 * normal[None, :], paths, axis=0)
    nrm = np.repeat(normal[None, :], paths, axis=0)
    score = np.zeros(paths)
    alive = np.arange(paths)
    while alive.size:
        d = cosine_directions(nrm, rng, alive.size)
        f, t = faces.nearest(o, d)
        hit = f >= 0
        f, t, d, idx = f[hit], t[hit], d[hit], alive[hit]
        y = o[hit] + t[:, None] * d
        # The face's front normal; a ray reaching its back is lost.
        n_face = np.zeros_like(y)
        n_face[np.arange(len(f)), faces.axis[f]] = faces.sign[f]
        front = (d * n_face).sum(1) < 0
        rho = np.where(front, faces.rho[f], 0.0)
        keep = rho > 0
        y, n_face, rho, idx = y[keep], n_face[keep], rho[keep], idx[keep]
        score[idx] += rho * direct_nee(faces, y, n_face, rng)
        go = rng.random(len(idx)) < rho
        o = y[go] + 1e-9 * n_face[go]
        nrm = n_face[go]
        alive = idx[go]
    return score


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("--room", default="open", choices=box_rooms.ROOMS)
    ap.add_argument("--paths", type=int, default=1 << 20, help="walks per sensor (default 2^20)")
    ap.add_argument("--batches", type=int, default=16)
    ap.add_argument("--sensors", default="", help="comma-separated sensor indices (default: all)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="")
    args = ap.parse_args(argv[1:])
    import check_rooms  # the closed-form direct light (same folder)
    faces = Faces(args.room)
    sensors = box_rooms.room_sensors(args.room)
    direct = check_rooms.closed_form_direct(args.room)
    indices = [int(s) for s in args.sensors.split(",")] if args.sensors else list(range(len(sensors)))
    os.makedirs(args.outdir, exist_ok=True)
    out = args.out or os.path.join(args.outdir, "tracer_box_%s.csv" % args.room)
    per_batch = max(1, args.paths // args.batches)
    rows = []
    t0 = time.time()
    def write(rows):
        # After every sensor (a stopped run keeps what it measured), atomically.
        tmp = out + ".tmp"
        with open(tmp, "w") as f:
            f.write("# box_tracer.py, box room %s, %d walks per sensor in %d batches, seed %d, %.0f s\n"
                    % (args.room, per_batch * args.batches, args.batches, args.seed, time.time() - t0))
            f.write("x,y,z,nx,ny,nz,kind,E,E_stderr_rel,paths,E_direct,E_indirect\n")
            for i, kind, p, n, e, se, paths, d, ind in rows:
                f.write("%s,%s,%s,%s,%s,%s,%s,%.9g,%.3g,%d,%.9g,%.9g\n"
                        % (p[0], p[1], p[2], n[0], n[1], n[2], kind, e, se, paths, d, ind))
        os.replace(tmp, out)

    for i in indices:
        kind, p, n = sensors[i]
        x, normal = np.array(p, dtype=float), np.array(n, dtype=float)
        means = []
        for b in range(args.batches):
            rng = np.random.default_rng([args.seed, i, b])
            means.append(indirect_walks(faces, x, normal, rng, per_batch).mean())
        ind = float(np.mean(means))
        se = float(np.std(means, ddof=1) / math.sqrt(len(means)))
        e = direct[i] + ind
        rows.append((i, kind, p, n, e, se / e if e > 0 else 0.0, per_batch * args.batches, direct[i], ind))
        sys.stderr.write("%s sensor %2d %-16s E = %.6f (direct %.6f)  stderr %.3f %%  %.0f s\n"
                         % (args.room, i, kind, e, direct[i], 100 * rows[-1][5], time.time() - t0))
        write(rows)
    print("box_tracer.py: wrote %s (%d sensors, %.0f s)" % (out, len(rows), time.time() - t0))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
