#!/usr/bin/env python3
"""Rooms of the 1990 radiosity-comparison kind (issue 18), and their sensors.

A closed 10 x 6 x 3 m room (x in [0, 10], y in [0, 6], z in [0, 3], metres,
+Z up), floor rho = 0.3, walls 0.5, ceiling 0.7 (grey), each surface facing
into the room; a 0.6 x 0.6 m luminaire flush in the ceiling at its centre
(x in [4.7, 5.3], y in [2.7, 3.3], z = 3, facing down, Ke = 100 W sr^-1 m^-2,
Kd = 0). The ceiling is one quad; beamrad cuts the luminaire out of it
(surface_cuts.h).

    python3 validation/box_rooms.py OUTDIR

writes into OUTDIR:
    open.obj/.mtl         the empty room
    partitions.obj/.mtl   the room with two full-height partitions: 0.1 m thick
                          solids at x in [3.3, 3.4] and [6.6, 6.7], from the wall
                          y = 0 to y = 4 (a 2 m gap at y in [4, 6]); their side
                          faces meet the floor, the ceiling and the wall in
                          T-junctions (nothing but faces: no top or bottom)
    sensors.csv           floor grid (z = 0, up), ceiling grid (z = 3, down),
                          corner points 0.25 m from two walls on the floor and
                          the ceiling, points behind the partitions

Every room is watertight: the tests (tests/transport/closed_room_test.cpp) build
the same geometry in C++ and require escaped power < 1e-5 of the emitted.
"""
import os
import sys

LX, LY, LZ = 10.0, 6.0, 3.0
RHO = {"floor": 0.3, "wall": 0.5, "ceiling": 0.7, "partition": 0.5}
KE = 100.0
LUM = (4.7, 5.3, 2.7, 3.3)
PARTITIONS = [(3.3, 3.4), (6.6, 6.7)]
PARTITION_Y = 4.0


def room_faces(partitions):
    f = [
        ("floor", "floor", [(0, 0, 0), (LX, 0, 0), (LX, LY, 0), (0, LY, 0)]),
        ("ceiling", "ceiling", [(0, 0, LZ), (0, LY, LZ), (LX, LY, LZ), (LX, 0, LZ)]),
        ("wall_y0", "wall", [(0, 0, 0), (0, 0, LZ), (LX, 0, LZ), (LX, 0, 0)]),
        ("wall_y6", "wall", [(0, LY, 0), (LX, LY, 0), (LX, LY, LZ), (0, LY, LZ)]),
        ("wall_x0", "wall", [(0, 0, 0), (0, LY, 0), (0, LY, LZ), (0, 0, LZ)]),
        ("wall_x10", "wall", [(LX, 0, 0), (LX, 0, LZ), (LX, LY, LZ), (LX, LY, 0)]),
        ("luminaire", "luminaire",
         [(LUM[0], LUM[2], LZ), (LUM[0], LUM[3], LZ), (LUM[1], LUM[3], LZ), (LUM[1], LUM[2], LZ)]),
    ]
    if partitions:
        for k, (x0, x1) in enumerate(PARTITIONS):
            y1 = PARTITION_Y
            f += [
                ("partition%d_xm" % k, "partition", [(x0, 0, 0), (x0, 0, LZ), (x0, y1, LZ), (x0, y1, 0)]),
                ("partition%d_xp" % k, "partition", [(x1, 0, 0), (x1, y1, 0), (x1, y1, LZ), (x1, 0, LZ)]),
                ("partition%d_end" % k, "partition", [(x0, y1, 0), (x0, y1, LZ), (x1, y1, LZ), (x1, y1, 0)]),
            ]
    return f


def sensors(partitions):
    s = []
    for x in (0.5, 1.5, 2.5, 3.9, 5.0, 6.1, 7.5, 8.5, 9.5):
        for y in (0.5, 2.0, 3.5, 5.5):
            s.append(("floor", (x, y, 0.0), (0, 0, 1)))
            s.append(("ceiling", (x, y, LZ), (0, 0, -1)))
    for x in (0.25, LX - 0.25):
        for y in (0.25, LY - 0.25):
            s.append(("corner_floor", (x, y, 0.0), (0, 0, 1)))
            s.append(("corner_ceiling", (x, y, LZ), (0, 0, -1)))
    for x, y, z, n in ((0.0, 3.0, 1.5, (1, 0, 0)), (5.0, 6.0, 2.0, (0, -1, 0)), (LX, 1.0, 1.0, (-1, 0, 0))):
        s.append(("wall", (x, y, z), n))
    return s


def _fmt(v):
    return ("%.6f" % v).rstrip("0").rstrip(".") if v != 0 else "0"


def write_room(outdir, stem, partitions):
    with open(os.path.join(outdir, stem + ".mtl"), "w") as f:
        f.write("# beamrad validation room (validation/box_rooms.py)\n")
        for name, rho in RHO.items():
            f.write("newmtl %s\nKd %s %s %s\n\n" % (name, _fmt(rho), _fmt(rho), _fmt(rho)))
        f.write("newmtl luminaire\nKd 0 0 0\nKe %s %s %s\n" % (_fmt(KE), _fmt(KE), _fmt(KE)))
    with open(os.path.join(outdir, stem + ".obj"), "w") as f:
        f.write("# beamrad validation room %s: 10 x 6 x 3 m, metres, +Z up (validation/box_rooms.py)\n" % stem)
        f.write("mtllib %s.mtl\n" % stem)
        index = 1
        for name, mat, verts in room_faces(partitions):
            f.write("o %s\nusemtl %s\n" % (name, mat))
            for v in verts:
                f.write("v %s %s %s\n" % tuple(_fmt(c) for c in v))
            f.write("f %s\n" % " ".join(str(index + k) for k in range(len(verts))))
            index += len(verts)


def main(argv):
    if len(argv) != 2:
        sys.stderr.write("usage: box_rooms.py OUTDIR\n")
        return 2
    outdir = argv[1]
    os.makedirs(outdir, exist_ok=True)
    write_room(outdir, "open", False)
    write_room(outdir, "partitions", True)
    with open(os.path.join(outdir, "sensors.csv"), "w") as f:
        f.write("x,y,z,nx,ny,nz\n")
        for _, p, n in sensors(True):
            f.write(",".join(_fmt(c) for c in tuple(p) + tuple(n)) + "\n")
    with open(os.path.join(outdir, "sensor_kinds.csv"), "w") as f:
        f.write("kind\n")
        for kind, _, _ in sensors(True):
            f.write(kind + "\n")
    print("box_rooms.py: wrote open.obj, partitions.obj, sensors.csv (%d sensors) in %s"
          % (len(sensors(True)), outdir))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
