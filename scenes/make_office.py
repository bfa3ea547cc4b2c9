#!/usr/bin/env python3
"""Writes scenes/office.obj and scenes/office.mtl, beamrad's default scene.

    python3 scenes/make_office.py            # writes next to this script
    python3 scenes/make_office.py OUT_DIR

Deterministic: same input, byte-identical output (no dates, fixed formatting).

The scene: metres, Z up, right-handed. An office (interior 4.0 x 3.5 x 2.8 m,
x in [0, 4], y in [0, 3.5]) with a desk under a ceiling luminaire, and a 0.15 m
thick partition wall at x in [4, 4.15] with an open doorway (0.9 x 2.1 m, no
door leaf) to a second room (3.0 x 3.5 m, x in [4.15, 7.15]) that has no
light of its own: it is lit only through the doorway.

Conventions (checked by assertions below and by tests/io/scenes_test.cpp):
  * every face is a planar convex polygon, counter-clockwise seen from its
    front, and its front (normal) faces the air space of a room;
  * the exterior shell is modelled by its inner faces only: nothing outside
    the building emits or reflects, so outer faces would only cost elements;
  * the partition wall is solid: its two faces (each split into three
    rectangles around the doorway) and the four reveal faces of the doorway
    (two jambs, the lintel's underside and the threshold);
  * the desk is a 30 mm thick top (a closed box) on four 50 mm square legs
    (side faces only; their tops are hidden under the desk top, their feet on
    the floor);
  * the luminaire is one single-sided emitting rectangle 1 cm below the
    ceiling, facing down.
"""

import math
import os
import sys

# --- dimensions (m) --------------------------------------------------------
OFFICE_X = 4.0          # office interior: x in [0, OFFICE_X]
DEPTH_Y = 3.5           # both rooms: y in [0, DEPTH_Y]
HEIGHT = 2.8            # floor z = 0, ceiling z = HEIGHT
WALL = 0.15             # partition thickness
ROOM2_X = 3.0           # second room interior length along x
DOOR_Y = (2.3, 3.2)     # doorway: 0.9 m wide, 0.3 m from the back wall
DOOR_H = 2.1
DESK_CENTER = (2.0, 1.5)
DESK_SIZE = (1.4, 0.7)  # along x, y
DESK_TOP_Z = 0.74       # working plane
DESK_THICK = 0.03
LEG = 0.05
LEG_INSET = 0.03
LUM_CENTER = (2.0, 1.5)
LUM_SIZE = (1.2, 0.3)
LUM_DROP = 0.01         # below the ceiling

# --- materials: name -> (Kd, Ke) -------------------------------------------
# Ke is radiance (W sr^-1 m^-2 per channel, as pbrt and Mitsuba read MTL Ke),
# neutral white. 22 gives about 320 lx direct and about 390 lx in all on the
# desk (see the estimate printed at the top of the OBJ); it is a luminance of
# 179 * 22 = 3940 cd/m^2 and a flux of about 179 * pi * 22 * 0.36 = 4450 lm,
# typical of a 1.2 m office panel.
LUM_KE = 22.0
MATERIALS = [
    ("walls", (0.6, 0.6, 0.6), None),
    ("floor", (0.2, 0.2, 0.2), None),
    ("ceiling", (0.7, 0.7, 0.7), None),
    # wood-ish; Rec.709 luminance 0.405
    ("desk", (0.55, 0.38, 0.22), None),
    ("luminaire", (0.8, 0.8, 0.8), (LUM_KE, LUM_KE, LUM_KE)),
]

# --- default camera: from the office's (0, 0) corner at eye height, looking
# across the desk towards the doorway.
CAMERA_EYE = (0.35, 0.3, 1.65)
CAMERA_TARGET = (3.2, 2.3, 0.95)


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def newell(poly):
    n = [0.0, 0.0, 0.0]
    for i, a in enumerate(poly):
        b = poly[(i + 1) % len(poly)]
        n[0] += (a[1] - b[1]) * (a[2] + b[2])
        n[1] += (a[2] - b[2]) * (a[0] + b[0])
        n[2] += (a[0] - b[0]) * (a[1] + b[1])
    return tuple(n)


def rect(axis, value, lo, hi, sign):
    """Axis-aligned rectangle in the plane coordinate[axis] = value.

    lo, hi: bounds on the two other axes in cyclic order (axis+1, axis+2), so
    that e[axis+1] x e[axis+2] = e[axis]. sign: +1 or -1, the direction of the
    front normal along `axis`. Returns the corners counter-clockwise seen from
    the front.
    """
    b, c = (axis + 1) % 3, (axis + 2) % 3
    corners = []
    for u, v in ((lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])):
        p = [0.0, 0.0, 0.0]
        p[axis], p[b], p[c] = value, u, v
        corners.append(tuple(p))
    if sign < 0:
        corners.reverse()
    poly = corners
    n = newell(poly)
    assert n[axis] * sign > 0 and abs(n[b]) < 1e-12 and abs(n[c]) < 1e-12, (axis, sign, n)
    return poly


X, Y, Z = 0, 1, 2


def wall_x(x, sign, y0, y1, z0, z1):  # plane x = const: other axes (y, z)
    return rect(X, x, (y0, z0), (y1, z1), sign)


def wall_y(y, sign, x0, x1, z0, z1):  # plane y = const: other axes (z, x)
    return rect(Y, y, (z0, x0), (z1, x1), sign)


def plane_z(z, sign, x0, x1, y0, y1):  # plane z = const: other axes (x, y)
    return rect(Z, z, (x0, y0), (x1, y1), sign)


def box_faces(lo, hi, skip=()):
    """Outward-facing faces of an axis-aligned box; skip names from
    {'-x', '+x', '-y', '+y', '-z', '+z'}."""
    faces = []
    if "-x" not in skip:
        faces.append(wall_x(lo[0], -1, lo[1], hi[1], lo[2], hi[2]))
    if "+x" not in skip:
        faces.append(wall_x(hi[0], +1, lo[1], hi[1], lo[2], hi[2]))
    if "-y" not in skip:
        faces.append(wall_y(lo[1], -1, lo[0], hi[0], lo[2], hi[2]))
    if "+y" not in skip:
        faces.append(wall_y(hi[1], +1, lo[0], hi[0], lo[2], hi[2]))
    if "-z" not in skip:
        faces.append(plane_z(lo[2], -1, lo[0], hi[0], lo[1], hi[1]))
    if "+z" not in skip:
        faces.append(plane_z(hi[2], +1, lo[0], hi[0], lo[1], hi[1]))
    return faces


def build():
    """Returns [(group, material, [polygon, ...]), ...] in output order."""
    x_wall_in, x_wall_out = OFFICE_X, OFFICE_X + WALL
    x_end = x_wall_out + ROOM2_X
    d0, d1 = DOOR_Y
    groups = []

    groups.append(("floor", "floor", [
        plane_z(0.0, +1, 0.0, OFFICE_X, 0.0, DEPTH_Y),
        plane_z(0.0, +1, x_wall_out, x_end, 0.0, DEPTH_Y),
    ]))
    groups.append(("ceiling", "ceiling", [
        plane_z(HEIGHT, -1, 0.0, OFFICE_X, 0.0, DEPTH_Y),
        plane_z(HEIGHT, -1, x_wall_out, x_end, 0.0, DEPTH_Y),
    ]))

    walls = [
        # office
        wall_x(0.0, +1, 0.0, DEPTH_Y, 0.0, HEIGHT),
        wall_y(0.0, +1, 0.0, OFFICE_X, 0.0, HEIGHT),
        wall_y(DEPTH_Y, -1, 0.0, OFFICE_X, 0.0, HEIGHT),
        # partition, office side (x = 4, facing -x): beside, above, beside the door
        wall_x(x_wall_in, -1, 0.0, d0, 0.0, HEIGHT),
        wall_x(x_wall_in, -1, d0, d1, DOOR_H, HEIGHT),
        wall_x(x_wall_in, -1, d1, DEPTH_Y, 0.0, HEIGHT),
        # partition, second-room side (x = 4.15, facing +x)
        wall_x(x_wall_out, +1, 0.0, d0, 0.0, HEIGHT),
        wall_x(x_wall_out, +1, d0, d1, DOOR_H, HEIGHT),
        wall_x(x_wall_out, +1, d1, DEPTH_Y, 0.0, HEIGHT),
        # second room
        wall_x(x_end, -1, 0.0, DEPTH_Y, 0.0, HEIGHT),
        wall_y(0.0, +1, x_wall_out, x_end, 0.0, HEIGHT),
        wall_y(DEPTH_Y, -1, x_wall_out, x_end, 0.0, HEIGHT),
    ]
    groups.append(("walls", "walls", walls))

    # Doorway reveals: faces of the partition's cut, facing into the opening.
    groups.append(("door_reveal", "walls", [
        wall_y(d0, +1, x_wall_in, x_wall_out, 0.0, DOOR_H),  # jamb
        wall_y(d1, -1, x_wall_in, x_wall_out, 0.0, DOOR_H),  # jamb
        plane_z(DOOR_H, -1, x_wall_in, x_wall_out, d0, d1),  # lintel underside
    ]))
    groups.append(("door_reveal", "floor", [
        plane_z(0.0, +1, x_wall_in, x_wall_out, d0, d1),  # threshold
    ]))

    cx, cy = DESK_CENTER
    hx, hy = DESK_SIZE[0] / 2, DESK_SIZE[1] / 2
    under = DESK_TOP_Z - DESK_THICK
    desk = box_faces((cx - hx, cy - hy, under), (cx + hx, cy + hy, DESK_TOP_Z))
    for sx in (-1, 1):
        for sy in (-1, 1):
            # leg centre, inset from the top's corner
            lx = cx + sx * (hx - LEG_INSET - LEG / 2)
            ly = cy + sy * (hy - LEG_INSET - LEG / 2)
            desk += box_faces((lx - LEG / 2, ly - LEG / 2, 0.0),
                              (lx + LEG / 2, ly + LEG / 2, under), skip=("-z", "+z"))
    groups.append(("desk", "desk", desk))

    lx, ly = LUM_CENTER
    groups.append(("luminaire", "luminaire", [
        plane_z(HEIGHT - LUM_DROP, -1, lx - LUM_SIZE[0] / 2, lx + LUM_SIZE[0] / 2,
                ly - LUM_SIZE[1] / 2, ly + LUM_SIZE[1] / 2),
    ]))
    return groups


def point_to_polygon_form_factor(p, n, poly):
    """Form factor from a differential area at p (unit normal n) to a polygon
    (Lambert's contour integral; the polygon must be wholly in front of p)."""
    total = 0.0
    for i, a in enumerate(poly):
        b = poly[(i + 1) % len(poly)]
        ra, rb = sub(a, p), sub(b, p)
        la, lb = math.sqrt(dot(ra, ra)), math.sqrt(dot(rb, rb))
        gamma = math.acos(max(-1.0, min(1.0, dot(ra, rb) / (la * lb))))
        c = cross(ra, rb)
        lc = math.sqrt(dot(c, c))
        total += gamma * dot(n, c) / lc
    return abs(total) / (2 * math.pi)


def estimates(groups):
    lum = [polys for g, m, polys in groups if g == "luminaire"][0][0]
    desk_point = (DESK_CENTER[0], DESK_CENTER[1], DESK_TOP_Z)
    f = point_to_polygon_form_factor(desk_point, (0.0, 0.0, 1.0), lum)
    e_direct = math.pi * LUM_KE * f  # W/m^2 per channel (neutral Ke)
    # Indirect: integrating-sphere approximation over the office alone,
    # E_ind = Phi * rho / (A * (1 - rho)), rho the area-weighted reflectance.
    area = {"floor": 0.0, "ceiling": 0.0, "walls": 0.0}
    for g, m, polys in groups:
        for poly in polys:
            if max(v[0] for v in poly) <= OFFICE_X + 1e-9 and m in area:
                area[m] += 0.5 * math.sqrt(dot(newell(poly), newell(poly)))
    rho = dict((name, kd[0]) for name, kd, _ in MATERIALS)
    a_total = sum(area.values())
    rho_avg = sum(area[k] * rho[k] for k in area) / a_total
    flux = math.pi * LUM_KE * LUM_SIZE[0] * LUM_SIZE[1]
    e_indirect = flux * rho_avg / (a_total * (1 - rho_avg))
    return f, e_direct, e_indirect


def fmt(x):
    s = "%.6f" % x
    s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def write(out_dir):
    groups = build()
    for _, _, polys in groups:
        for poly in polys:
            # planar, axis-aligned and convex by construction; check orientation sanity
            assert len(poly) >= 3 and dot(newell(poly), newell(poly)) > 0

    vertices, index = [], {}
    faces = []  # (group, material, [indices])
    for g, m, polys in groups:
        for poly in polys:
            ids = []
            for v in poly:
                key = tuple(fmt(c) for c in v)
                if key not in index:
                    index[key] = len(vertices) + 1
                    vertices.append(key)
                ids.append(index[key])
            faces.append((g, m, ids))

    f, e_direct, e_indirect = estimates(groups)
    lux = 179.0  # neutral Ke: 179 * (0.265 + 0.670 + 0.065) * E
    lines = [
        "# office.obj - beamrad's default scene, written by scenes/make_office.py (do not edit).",
        "# Metres, Z up. An office (4.0 x 3.5 x 2.8 m) with a desk under a ceiling luminaire,",
        "# a 0.15 m partition with an open 0.9 x 2.1 m doorway, and a second room (3.0 x 3.5 m)",
        "# lit only through the doorway. Faces are counter-clockwise seen from the room side.",
        "# camera: %s" % ",".join(fmt(c) for c in CAMERA_EYE + CAMERA_TARGET),
        "#   (eye x,y,z then target x,y,z: from the office corner across the desk to the door)",
        "# luminaire: %s x %s m, Ke %s (W sr^-1 m^-2); desk centre at z = %s:" % (
            fmt(LUM_SIZE[0]), fmt(LUM_SIZE[1]), fmt(LUM_KE), fmt(DESK_TOP_Z)),
        "#   form factor to the luminaire F = %.4f, direct E = pi Ke F = %.2f W/m^2 = %.0f lx;" % (
            f, e_direct, lux * e_direct),
        "#   interreflection (integrating-sphere estimate) adds about %.0f lx -> about %.0f lx." % (
            lux * e_indirect, lux * (e_direct + e_indirect)),
        "# %d vertices, %d faces." % (len(vertices), len(faces)),
        "",
        "mtllib office.mtl",
        "",
    ]
    for v in vertices:
        lines.append("v %s %s %s" % v)
    current = None
    for g, m, ids in faces:
        if (g, m) != current:
            lines.append("")
            lines.append("g %s" % g)
            lines.append("usemtl %s" % m)
            current = (g, m)
        lines.append("f " + " ".join(str(i) for i in ids))
    with open(os.path.join(out_dir, "office.obj"), "w", newline="\n") as fh:
        fh.write("\n".join(lines) + "\n")

    mtl = [
        "# office.mtl - written by scenes/make_office.py (do not edit).",
        "# Kd: diffuse reflectance (linear RGB). Ke: emitted radiance, W sr^-1 m^-2 per channel.",
        "",
    ]
    for name, kd, ke in MATERIALS:
        mtl.append("newmtl %s" % name)
        mtl.append("Kd %s %s %s" % tuple(fmt(c) for c in kd))
        if ke:
            mtl.append("Ke %s %s %s" % tuple(fmt(c) for c in ke))
        mtl.append("")
    with open(os.path.join(out_dir, "office.mtl"), "w", newline="\n") as fh:
        fh.write("\n".join(mtl))
    print("office.obj: %d vertices, %d faces; desk: %.0f lx direct, ~%.0f lx total" % (
        len(vertices), len(faces), lux * e_direct, lux * (e_direct + e_indirect)))


if __name__ == "__main__":
    write(sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__)))
