#!/usr/bin/env python3
"""Writes the contact scenes of issue 15 (scenes/contact-*.obj and contact.mtl).

    python3 scenes/make_contact_scenes.py            # writes next to this script
    python3 scenes/make_contact_scenes.py OUT_DIR

Deterministic: same input, byte-identical output. Metres, Z up. Every face is a
planar convex polygon, counter-clockwise seen from its front, its front facing
the air space. Surfaces touch as architectural models do: the walls stand on the
floor and meet the ceiling, the ceiling is cut around a luminaire set flush in
it, furniture stands on the floor.

  contact-flush.obj      an empty room 5 x 4 x 2.8 m (convex: nothing between any
                         two of its surfaces); a 1 x 1 m luminaire flush in the
                         ceiling, the ceiling cut in four rectangles around it.
  contact-lowered.obj    the same room with the luminaire lowered by 1 cm.
  contact-flush-uncut.obj  the same room with the ceiling one rectangle and the luminaire
                         lying on it, coplanar (as many models draw it: beamrad cuts the
                         ceiling around it when loading, scene/coplanar_covers.h).
  contact-furnished.obj  a room 6 x 5 x 2.8 m with two flush luminaires, four desks
                         on legs, four chairs on legs and two cabinets standing on
                         the floor near the walls.
"""

import os
import sys

H = 2.8


def newell(p):
    n = [0.0, 0.0, 0.0]
    for i in range(len(p)):
        a, b = p[i], p[(i + 1) % len(p)]
        n[0] += (a[1] - b[1]) * (a[2] + b[2])
        n[1] += (a[2] - b[2]) * (a[0] + b[0])
        n[2] += (a[0] - b[0]) * (a[1] + b[1])
    return n


def face(points, normal):
    """The polygon wound counter-clockwise seen from `normal`'s side."""
    n = newell(points)
    if sum(n[k] * normal[k] for k in range(3)) < 0:
        points = list(reversed(points))
    return points


def rect(axis, value, lo, hi, normal_sign):
    """Axis-aligned rectangle in the plane coordinate[axis] = value; lo, hi: the other two
    coordinates' ranges (in increasing axis order)."""
    others = [k for k in range(3) if k != axis]
    pts = []
    for a, b in ((lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])):
        p = [0.0, 0.0, 0.0]
        p[axis] = value
        p[others[0]] = a
        p[others[1]] = b
        pts.append(tuple(p))
    normal = [0.0, 0.0, 0.0]
    normal[axis] = normal_sign
    return face(pts, normal)


def box(x0, x1, y0, y1, z0, z1, skip=()):
    """Outward faces of a box, by name: -x +x -y +y -z +z (skip some)."""
    faces = []
    spec = [("-x", 0, x0, (y0, z0), (y1, z1), -1), ("+x", 0, x1, (y0, z0), (y1, z1), 1),
            ("-y", 1, y0, (x0, z0), (x1, z1), -1), ("+y", 1, y1, (x0, z0), (x1, z1), 1),
            ("-z", 2, z0, (x0, y0), (x1, y1), -1), ("+z", 2, z1, (x0, y0), (x1, y1), 1)]
    for name, axis, value, lo, hi, sign in spec:
        if name not in skip:
            faces.append(rect(axis, value, lo, hi, sign))
    return faces


class Obj:
    def __init__(self):
        self.groups = []  # (material, [faces])

    def add(self, material, faces):
        self.groups.append((material, faces))

    def write(self, path, header):
        lines = ["# " + h for h in header] + ["", "mtllib contact.mtl", ""]
        verts, index = [], {}
        body = []
        for material, faces in self.groups:
            body.append("g " + material)
            body.append("usemtl " + material)
            for f in faces:
                ids = []
                for p in f:
                    key = tuple(round(c, 6) for c in p)
                    if key not in index:
                        index[key] = len(verts) + 1
                        verts.append(key)
                    ids.append(index[key])
                body.append("f " + " ".join(str(i) for i in ids))
        for v in verts:
            lines.append("v %s %s %s" % tuple(fmt(c) for c in v))
        lines.append("")
        lines += body
        with open(path, "w") as out:
            out.write("\n".join(lines) + "\n")


def fmt(c):
    s = ("%.6f" % c).rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def room(obj, sx, sy, panels, drop=0.0, cut=True):
    """Inner faces of a room [0, sx] x [0, sy] x [0, H]; `panels` are luminaires
    (x0, x1, y0, y1) flush in the ceiling (or `drop` below it), the ceiling cut
    into rectangles around them (one rectangle under them when not `cut`)."""
    obj.add("floor", [rect(2, 0.0, (0, 0), (sx, sy), 1)])
    obj.add("walls", [rect(0, 0.0, (0, 0), (sy, H), 1), rect(0, sx, (0, 0), (sy, H), -1),
                      rect(1, 0.0, (0, 0), (sx, H), 1), rect(1, sy, (0, 0), (sx, H), -1)])
    # Ceiling: cut along the panels' y lines into strips, each strip along x.
    ys = sorted({0.0, sy} | ({p[2] for p in panels} | {p[3] for p in panels} if cut else set()))
    ceiling = []
    for y0, y1 in zip(ys, ys[1:]):
        xs = [0.0]
        for p in sorted(panels) if cut else []:
            if p[2] <= y0 and y1 <= p[3]:
                xs += [p[0], p[1]]
        xs.append(sx)
        for k in range(0, len(xs), 2):
            if xs[k + 1] > xs[k]:
                ceiling.append(rect(2, H, (xs[k], y0), (xs[k + 1], y1), -1))
    obj.add("ceiling", ceiling)
    obj.add("luminaire", [rect(2, H - drop, (p[0], p[2]), (p[1], p[3]), -1) for p in panels])


def desk(obj, cx, cy, w=1.4, d=0.7, top=0.74, thick=0.03, leg=0.05):
    x0, x1, y0, y1 = cx - w / 2, cx + w / 2, cy - d / 2, cy + d / 2
    obj.add("desk", box(x0, x1, y0, y1, top - thick, top))
    legs = []
    for lx, ly in ((x0 + 0.03, y0 + 0.03), (x1 - 0.03 - leg, y0 + 0.03),
                   (x0 + 0.03, y1 - 0.03 - leg), (x1 - 0.03 - leg, y1 - 0.03 - leg)):
        legs += box(lx, lx + leg, ly, ly + leg, 0.0, top - thick, skip=("-z", "+z"))
    obj.add("desk", legs)


def chair(obj, cx, cy, s=0.45, seat=0.45, back=0.9, leg=0.04, facing=1):
    x0, x1, y0, y1 = cx - s / 2, cx + s / 2, cy - s / 2, cy + s / 2
    obj.add("chair", box(x0, x1, y0, y1, seat - 0.04, seat))
    legs = []
    for lx, ly in ((x0, y0), (x1 - leg, y0), (x0, y1 - leg), (x1 - leg, y1 - leg)):
        legs += box(lx, lx + leg, ly, ly + leg, 0.0, seat - 0.04, skip=("-z", "+z"))
    obj.add("chair", legs)
    by0, by1 = (y1 - 0.03, y1) if facing > 0 else (y0, y0 + 0.03)
    obj.add("chair", box(x0, x1, by0, by1, seat, back, skip=("-z",)))


def shelf(obj, x0, x1, y0, y1, height=1.8):
    # A closed cabinet standing on the floor (no face below it), its back 2 cm from a wall (a
    # face hidden behind it would break the scenes' orientation rule).
    obj.add("shelf", box(x0, x1, y0, y1, 0.0, height, skip=("-z",)))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(out, "contact.mtl"), "w") as f:
        f.write("# contact.mtl - written by scenes/make_contact_scenes.py (do not edit).\n"
                "# Kd: diffuse reflectance. Ke: emitted radiance, W sr^-1 m^-2 per channel.\n\n"
                "newmtl walls\nKd 0.6 0.6 0.6\n\nnewmtl floor\nKd 0.3 0.3 0.3\n\n"
                "newmtl ceiling\nKd 0.75 0.75 0.75\n\nnewmtl desk\nKd 0.55 0.38 0.22\n\n"
                "newmtl chair\nKd 0.2 0.25 0.4\n\nnewmtl shelf\nKd 0.5 0.5 0.45\n\n"
                "newmtl luminaire\nKd 0.8 0.8 0.8\nKe 10 10 10\n")
    panel = [(2.0, 3.0, 1.5, 2.5)]
    for name, drop, what in (("contact-flush", 0.0, "flush in"), ("contact-lowered", 0.01,
                                                                  "1 cm below")):
        obj = Obj()
        room(obj, 5.0, 4.0, panel, drop)
        obj.write(os.path.join(out, name + ".obj"), [
            name + ".obj - written by scenes/make_contact_scenes.py (do not edit).",
            "Metres, Z up. An empty room 5 x 4 x 2.8 m; a 1 x 1 m luminaire " + what,
            "the ceiling, which is cut into four rectangles around it (issue 15).",
            "camera: 0.3,0.3,1.6,4.2,3.2,1.9"])
    obj = Obj()
    room(obj, 5.0, 4.0, panel, cut=False)
    obj.write(os.path.join(out, "contact-flush-uncut.obj"), [
        "contact-flush-uncut.obj - written by scenes/make_contact_scenes.py (do not edit).",
        "Metres, Z up. The room of contact-flush.obj with its ceiling one rectangle and the",
        "1 x 1 m luminaire lying on it, coplanar and uncut (issue 15).",
        "camera: 0.3,0.3,1.6,4.2,3.2,1.9"])
    obj = Obj()
    room(obj, 6.0, 5.0, [(1.5, 2.5, 2.0, 3.0), (3.5, 4.5, 2.0, 3.0)])
    for cx, cy in ((1.6, 1.2), (4.2, 1.2), (1.6, 3.8), (4.2, 3.8)):
        desk(obj, cx, cy)
        chair(obj, cx, cy - 0.65 if cy < 2.5 else cy + 0.65, facing=-1 if cy < 2.5 else 1)
    shelf(obj, 0.02, 0.42, 1.9, 3.1)
    shelf(obj, 5.58, 5.98, 1.9, 3.1)
    obj.write(os.path.join(out, "contact-furnished.obj"), [
        "contact-furnished.obj - written by scenes/make_contact_scenes.py (do not edit).",
        "Metres, Z up. A room 6 x 5 x 2.8 m, two 1 x 1 m luminaires flush in the cut",
        "ceiling, four desks and four chairs on legs, two shelves standing on the floor.",
        "camera: 0.3,0.3,1.6,5.0,4.2,0.9"])


if __name__ == "__main__":
    main()
