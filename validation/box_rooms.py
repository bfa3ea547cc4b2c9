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
    furnished.obj/.mtl    the empty room furnished (FURNITURE): two desks on
                          legs (0.03 m tops at 0.72 m on four 0.05 m square
                          legs), a shelf against the wall x = 0, a cabinet
                          against the wall y = 0; boxes of faces only, none
                          where a box touches the floor or a wall
    sensors.csv           floor grid (z = 0, up), ceiling grid (z = 3, down),
                          corner points 0.25 m from two walls on the floor and
                          the ceiling, points behind the partitions
    sensor_kinds.csv      the kind of each line of sensors.csv
    furnished_sensors.csv, furnished_kinds.csv
                          the same 83 sensors (none is inside the furniture)
                          and FURNISHED_SENSORS: floor points in the
                          furniture's shadow, desk and cabinet tops, floor
                          corners between furniture and walls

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
RHO_FURNITURE = {"desk": 0.4, "shelf": 0.5, "cabinet": 0.6}
DESK_TOP, DESK_THICK, LEG = 0.72, 0.03, 0.05
DESKS = [(1.0, 2.6, 1.6, 2.4), (7.0, 8.6, 3.0, 3.8)]  # x0, x1, y0, y1 of the tops
SHELF = (0.0, 0.4, 3.6, 5.2, 2.0)    # x0, x1, y0, y1, height: against the wall x = 0
CABINET = (6.5, 7.2, 0.0, 0.45, 1.0)  # against the wall y = 0
FURNISHED_SENSORS = [
    ("floor_shadow", (1.8, 2.0, 0.0), (0, 0, 1)),       # under desk 0
    ("floor_shadow", (7.8, 3.4, 0.0), (0, 0, 1)),       # under desk 1
    ("floor_shadow", (0.8, 2.0, 0.0), (0, 0, 1)),       # beside desk 0, away from the luminaire
    ("floor_shadow", (6.85, 0.6, 0.0), (0, 0, 1)),      # in front of the cabinet
    ("floor_shadow", (0.6, 4.4, 0.0), (0, 0, 1)),       # in front of the shelf
    ("floor_shadow", (8.8, 3.4, 0.0), (0, 0, 1)),       # beside desk 1, away from the luminaire
    ("desk_top", (1.8, 2.0, DESK_TOP), (0, 0, 1)),
    ("desk_top", (2.4, 1.8, DESK_TOP), (0, 0, 1)),
    ("desk_top", (7.8, 3.4, DESK_TOP), (0, 0, 1)),
    ("desk_top", (7.2, 3.6, DESK_TOP), (0, 0, 1)),
    ("furniture_top", (6.85, 0.225, CABINET[4]), (0, 0, 1)),
    ("furniture_top", (0.2, 4.4, SHELF[4]), (0, 0, 1)),
    ("furniture_corner", (6.45, 0.05, 0.0), (0, 0, 1)),  # between the cabinet and the wall y = 0
    ("furniture_corner", (0.45, 3.55, 0.0), (0, 0, 1)),  # between the shelf and the wall x = 0
    ("furniture_corner", (0.45, 5.25, 0.0), (0, 0, 1)),
]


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


def box_faces(name, mat, x0, x1, y0, y1, z0, z1, skip=()):
    """The faces of an axis-aligned box, fronts outwards, leaving out the
    sides named in skip (those touching the floor or a wall)."""
    sides = {
        "zm": [(x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0)],
        "zp": [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)],
        "ym": [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)],
        "yp": [(x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0)],
        "xm": [(x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0)],
        "xp": [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)],
    }
    return [("%s_%s" % (name, k), mat, v) for k, v in sides.items() if k not in skip]


def furniture_faces():
    f = []
    for d, (x0, x1, y0, y1) in enumerate(DESKS):
        f += box_faces("desk%d_top" % d, "desk", x0, x1, y0, y1, DESK_TOP - DESK_THICK, DESK_TOP)
        for k, (lx, ly) in enumerate(((x0 + 0.02, y0 + 0.02), (x1 - 0.02 - LEG, y0 + 0.02),
                                      (x1 - 0.02 - LEG, y1 - 0.02 - LEG), (x0 + 0.02, y1 - 0.02 - LEG))):
            # the leg ends under the top: its top face would lie on the top's bottom face
            f += box_faces("desk%d_leg%d" % (d, k), "desk", lx, lx + LEG, ly, ly + LEG, 0.0,
                           DESK_TOP - DESK_THICK, skip=("zm", "zp"))
    x0, x1, y0, y1, h = SHELF
    f += box_faces("shelf", "shelf", x0, x1, y0, y1, 0.0, h, skip=("zm", "xm"))
    x0, x1, y0, y1, h = CABINET
    f += box_faces("cabinet", "cabinet", x0, x1, y0, y1, 0.0, h, skip=("zm", "ym"))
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


def write_room(outdir, stem, partitions, furnished=False):
    with open(os.path.join(outdir, stem + ".mtl"), "w") as f:
        f.write("# beamrad validation room (validation/box_rooms.py)\n")
        for name, rho in list(RHO.items()) + (list(RHO_FURNITURE.items()) if furnished else []):
            f.write("newmtl %s\nKd %s %s %s\n\n" % (name, _fmt(rho), _fmt(rho), _fmt(rho)))
        f.write("newmtl luminaire\nKd 0 0 0\nKe %s %s %s\n" % (_fmt(KE), _fmt(KE), _fmt(KE)))
    with open(os.path.join(outdir, stem + ".obj"), "w") as f:
        f.write("# beamrad validation room %s: 10 x 6 x 3 m, metres, +Z up (validation/box_rooms.py)\n" % stem)
        f.write("mtllib %s.mtl\n" % stem)
        index = 1
        for name, mat, verts in room_faces(partitions) + (furniture_faces() if furnished else []):
            f.write("o %s\nusemtl %s\n" % (name, mat))
            for v in verts:
                f.write("v %s %s %s\n" % tuple(_fmt(c) for c in v))
            f.write("f %s\n" % " ".join(str(index + k) for k in range(len(verts))))
            index += len(verts)


def write_sensors(outdir, stem, sensor_list):
    with open(os.path.join(outdir, stem + "sensors.csv"), "w") as f:
        f.write("x,y,z,nx,ny,nz\n")
        for _, p, n in sensor_list:
            f.write(",".join(_fmt(c) for c in tuple(p) + tuple(n)) + "\n")
    with open(os.path.join(outdir, stem + ("kinds.csv" if stem else "sensor_kinds.csv")), "w") as f:
        f.write("kind\n")
        for kind, _, _ in sensor_list:
            f.write(kind + "\n")


ROOMS = ("open", "partitions", "furnished")


def room_sensors(room):
    """The sensors of a room, in the order of its sensors file."""
    return sensors(True) + (FURNISHED_SENSORS if room == "furnished" else [])


def sensors_file(room):
    return "furnished_sensors.csv" if room == "furnished" else "sensors.csv"


def main(argv):
    if len(argv) != 2:
        sys.stderr.write("usage: box_rooms.py OUTDIR\n")
        return 2
    outdir = argv[1]
    os.makedirs(outdir, exist_ok=True)
    write_room(outdir, "open", False)
    write_room(outdir, "partitions", True)
    write_room(outdir, "furnished", False, furnished=True)
    write_sensors(outdir, "", sensors(True))
    write_sensors(outdir, "furnished_", room_sensors("furnished"))
    print("box_rooms.py: wrote open.obj, partitions.obj, sensors.csv (%d sensors), furnished.obj, "
          "furnished_sensors.csv (%d sensors) in %s"
          % (len(sensors(True)), len(room_sensors("furnished")), outdir))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
