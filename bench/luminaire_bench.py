#!/usr/bin/env python3
"""Cost of photometric luminaires against diffuse emitters of the same size (issue 17).

One grey room, 16 m x 12 m x 3 m, with eight free-standing cabinets (1.6 x 0.6 x 1.8 m) so
that shadow rays have something to hit. Two versions of its lighting, the same 20 positions
(a 5 x 4 grid 1 cm below the ceiling):

  diffuse     20 emitter quads 0.6 m x 0.6 m facing down, Ke chosen so that each emits
              the luminaire's flux (1000 cd cos-law downlight: pi * 1000 lm);
  luminaires  the same room without the quads, lit by one placement statement
              `grid cosine.ies 5x4 over 0 0 16 12 at 2.99`: 20 luminaires of a type C IES
              file (axially symmetric, I = 1000 cos(gamma) cd, a 0.6 m x 0.6 m opening),
              written here into the output folder.

Both go through `beamrad bench` (the same binary, the same options: --threads 1, the modes
of --modes, --mesh-size 0.25, --patch-size 1, --repeat REPEAT, the luminaires by
--luminaire), one after the other, ROUNDS times, twice: the 20 emitter shots alone
(--max-shots 20: the direct light, where the two differ) and to --converge CONVERGE (the
whole solve, whose later shots of reflected light are the same work in both). The script
reports, per stop and mode, the median over the rounds of bench's median solve time, rays
and shots, and the ratio luminaires / diffuse. Run from the repository root after a Release
build:

    python3 bench/luminaire_bench.py [--repeat 3] [--rounds 1] [--modes none,all]
        [--converge 0.02] [--binary build/apps/beamrad]
"""
import argparse
import json
import math
import os
import statistics
import subprocess

ROOM = (16.0, 12.0, 3.0)
SIDE = 0.6
I0 = 1000.0  # cd at nadir


def box_faces(lo, hi, inward):
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    faces = [
        [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)],  # bottom, normal +z
        [(x0, y0, z1), (x0, y1, z1), (x1, y1, z1), (x1, y0, z1)],  # top, normal -z
        [(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)],  # x0, normal +x
        [(x1, y0, z0), (x1, y0, z1), (x1, y1, z1), (x1, y1, z0)],  # x1, normal -x
        [(x0, y0, z0), (x0, y0, z1), (x1, y0, z1), (x1, y0, z0)],  # y0, normal +y
        [(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)],  # y1, normal -y
    ]
    return faces if inward else [list(reversed(f)) for f in faces]


def positions():
    nx, ny = 5, 4
    return [((i + 0.5) * ROOM[0] / nx, (j + 0.5) * ROOM[1] / ny, ROOM[2] - 0.01)
            for j in range(ny) for i in range(nx)]


def write_scene(path, with_emitters):
    faces = [("room", "grey", f) for f in box_faces((0, 0, 0), ROOM, True)]
    for k in range(8):
        x, y = 1.5 + (k % 4) * 3.7, 3.0 + (k // 4) * 5.0
        for f in box_faces((x, y, 0), (x + 1.6, y + 0.6, 1.8), False)[1:]:  # no bottom
            faces.append(("cabinet", "grey", f))
    if with_emitters:
        h = SIDE / 2
        for (x, y, z) in positions():
            faces.append(("light", "light", [(x - h, y - h, z), (x - h, y + h, z),
                                              (x + h, y + h, z), (x + h, y - h, z)]))
    base = os.path.splitext(path)[0]
    # Each quad emits the luminaire's flux: pi * I0 lm = 179 * pi * Ke * A (grey Ke) in W.
    ke = I0 / (179.0 * SIDE * SIDE)
    with open(base + ".mtl", "w") as m:
        m.write("newmtl grey\nKd 0.5 0.5 0.5\n")
        m.write("newmtl light\nKd 0 0 0\nKe %.9g %.9g %.9g\n" % (ke, ke, ke))
    with open(path, "w") as o:
        o.write("mtllib %s\n" % os.path.basename(base + ".mtl"))
        n = 0
        for group, mat, f in faces:
            o.write("g %s\nusemtl %s\n" % (group, mat))
            for p in f:
                o.write("v %.6f %.6f %.6f\n" % p)
            o.write("f %s\n" % " ".join(str(n + i + 1) for i in range(len(f))))
            n += len(f)


def write_luminaires(folder):
    v = [2.5 * i for i in range(37)]  # 0..90
    with open(os.path.join(folder, "cosine.ies"), "w") as f:
        f.write("IESNA:LM-63-2002\n[LUMINAIRE] 1000 cd cosine downlight, 0.6 m square\nTILT=NONE\n")
        f.write("1 -1 1.0 %d 1 1 2 %.3f %.3f 0\n1.0 1.0 30\n" % (len(v), SIDE, SIDE))
        f.write(" ".join("%g" % a for a in v) + "\n0\n")
        f.write(" ".join("%.6f" % (I0 * math.cos(math.radians(a))) for a in v) + "\n")
    # The grid's cell centres are positions() (5 x 4 over the room, 1 cm under the ceiling).
    return "grid %s 5x4 over 0 0 %g %g at %g" % (os.path.join(folder, "cosine.ies"), ROOM[0],
                                                 ROOM[1], ROOM[2] - 0.01)


def bench(binary, scene, extra, out_json, a, stop):
    cmd = [binary, "bench", scene, "--json", out_json, "--threads", "1", "--modes", a.modes,
           "--repeat", str(a.repeat), "--mesh-size", "0.25", "--patch-size", "1", "--quiet",
           "--no-raw-embree"] + stop + extra
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(out_json) as f:
        report = json.load(f)
    return {r["mode"]: r for r in report["scenes"][0]["runs"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--modes", default="none,all")
    ap.add_argument("--converge", default="0.02")
    ap.add_argument("--binary", default="build/apps/beamrad")
    ap.add_argument("--out", default="out/luminaire-bench")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    diffuse, dark = os.path.join(a.out, "diffuse.obj"), os.path.join(a.out, "dark.obj")
    write_scene(diffuse, True)
    write_scene(dark, False)
    grid = write_luminaires(a.out)
    for label, stop in (("20 emitter shots (--max-shots 20)", ["--max-shots", "20"]),
                        ("whole solve (--converge %s)" % a.converge, ["--converge", a.converge])):
        runs = {"diffuse": [], "luminaires": []}
        for _ in range(a.rounds):
            for name, scene, extra in (("diffuse", diffuse, []),
                                       ("luminaires", dark, ["--luminaire", grid])):
                runs[name].append(bench(a.binary, scene, extra,
                                        os.path.join(a.out, name + ".json"), a, stop))
        print(label)
        for mode in a.modes.split(","):
            med = {}
            for name in ("diffuse", "luminaires"):
                rs = [r[mode] for r in runs[name]]
                med[name] = statistics.median(r["median_s"] for r in rs)
                print("  %-5s %-10s solve %.3f s (bench medians %s)  shots %d  rays %d  "
                      "max rel diff vs none %.1e"
                      % (mode, name, med[name], ", ".join("%.3f" % r["median_s"] for r in rs),
                         rs[-1]["shots"], rs[-1]["rays_cast"],
                         rs[-1].get("max_rel_diff_vs_none", 0.0)))
            print("  %-5s ratio luminaires / diffuse = %.3f (issue 17 asks <= 1.2)"
                  % (mode, med["luminaires"] / med["diffuse"]))


if __name__ == "__main__":
    main()
