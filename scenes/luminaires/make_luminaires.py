#!/usr/bin/env python3
"""Writes the four synthetic photometric files of scenes/luminaires/ (provenance:
scenes/README.md). Their distributions are analytic, sampled on the grids
below, so a test can check the readers against known values:

  wallwasher.ies  IES LM-63-2002, type C, bilateral about the 0-180 plane
                  (horizontal angles 0..180 by 15), TILT=INCLUDE, one 3000 lm
                  lamp, round luminous opening 0.2 m (width -0.2, metres):
                  I(C, g) = 600 cos(g)^1.5 (1 + 0.6 sin(g) cos(C)) cd for g <= 90, 0 above.
  asymmetric.ldt  EULUMDAT, Isym 0 (no symmetry), Mc = 24 C-planes by 15,
                  Ng = 37 gamma angles 0..180 by 5, 600 x 300 mm luminous
                  area, one 4000 lm lamp; intensities in cd/klm:
                  I(C, g) = 250 cos(g)^2 (1 + 0.3 cos(C) + 0.2 sin(C) sin(g)) for g <= 90,
                  I(C, g) = 20 (-cos g) for g > 90 (an uplight part).
                  LORL is the analytic flux of that function / lamp flux
                  (fine numerical integration here), so the file's stated
                  photometric lumens are the continuous function's, not the
                  table's.
  flood_typeb.ies IES LM-63-2002, type B (a floodlight), laterally symmetric
                  (horizontal angles H 0..90 by 10, vertical V -90..90 by 10), one
                  20000 lm lamp, 400 W, a 0.4 m x 0.3 m opening (metres):
                  I(H, V) = 3000 cos(H)^3 cos(V)^2 (1 + 0.3 sin(V)) cd.
  signal_typea.ies IES LM-63-2002, type A (an automotive-style signal lamp),
                  laterally symmetric (horizontal angles H 0..90 by 10, vertical
                  V -90..90 by 10), one 2000 lm lamp, 21 W, a 0.15 m x 0.10 m
                  opening (metres):
                  I(H, V) = 900 cos(H)^2 cos(V)^4 (1 + 0.4 sin(V)) cd.
Run: python3 scenes/luminaires/make_luminaires.py (writes beside itself).
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def wallwasher(c, g):
    if g > 90:
        return 0.0
    gr, cr = math.radians(g), math.radians(c)
    return 600 * math.cos(gr) ** 1.5 * (1 + 0.6 * math.sin(gr) * math.cos(cr))


def asym(c, g):
    gr, cr = math.radians(g), math.radians(c)
    if g <= 90:
        return 250 * math.cos(gr) ** 2 * (1 + 0.3 * math.cos(cr) + 0.2 * math.sin(cr) * math.sin(gr))
    return 20 * (-math.cos(gr))


def write_ies():
    v = [5 * i for i in range(19)]        # 0..90
    h = [15 * i for i in range(13)]       # 0..180
    lines = [
        "IESNA:LM-63-2002",
        "[TEST] beamrad synthetic 1",
        "[MANUFAC] beamrad test data (scenes/luminaires/make_luminaires.py)",
        "[LUMINAIRE] Bilateral wall-washer, analytic",
        "[LAMP] one 3000 lm lamp",
        "TILT=INCLUDE",
        "1",
        "4",
        "0 30 60 90",
        "1.0 0.98 0.95 0.90",
        "1 3000 1.0 %d %d 1 2 -0.2 0 0" % (len(v), len(h)),
        "1.0 1.0 35",
        " ".join("%g" % a for a in v),
        " ".join("%g" % a for a in h),
    ]
    for c in h:
        vals = ["%.4f" % wallwasher(c, g) for g in v]
        for k in range(0, len(vals), 10):
            lines.append(" ".join(vals[k:k + 10]))
    with open(os.path.join(HERE, "wallwasher.ies"), "w") as f:
        f.write("\r\n".join(lines) + "\r\n")  # CR LF, as most manufacturers' files


def flux(func, n_c=720, n_g=720):
    total = 0.0
    for i in range(n_c):
        c = (i + 0.5) * 360.0 / n_c
        for j in range(n_g):
            g0, g1 = j * 180.0 / n_g, (j + 1) * 180.0 / n_g
            g = 0.5 * (g0 + g1)
            total += func(c, g) * (math.cos(math.radians(g0)) - math.cos(math.radians(g1))) * math.radians(360.0 / n_c)
    return total


def write_ldt():
    mc, ng = 24, 37
    cs = [15 * i for i in range(mc)]
    gs = [5 * i for i in range(ng)]
    lamp_flux = 4000.0
    # asym() is in cd/klm: luminaire flux = flux(asym) * lamp_flux / 1000.
    lor = flux(asym) / 1000.0
    down = 0.0
    lines = [
        "beamrad synthetic luminaire (scenes/luminaires/make_luminaires.py)",
        "3", "0", str(mc), "15", str(ng), "5",
        "beamrad-2", "Asymmetric recessed panel, analytic", "BR-ASYM-1", "asymmetric.ldt",
        "2026-12-17 beamrad",
        "620", "320", "60",
        "600", "300", "0", "0", "0", "0",
        "%.2f" % (100.0 * flux(lambda c, g: asym(c, g) if g <= 90 else 0.0) / 1000.0 / lor),
        "%.4f" % (100.0 * lor),
        "1.0", "0", "1",
        "1", "LED module", "%.0f" % lamp_flux, "4000", "80", "38",
    ]
    lines += ["0.5"] * 10
    lines += ["%g" % c for c in cs]
    lines += ["%g" % g for g in gs]
    for c in cs:
        lines += ["%.4f" % asym(c, g) for g in gs]
    with open(os.path.join(HERE, "asymmetric.ldt"), "w") as f:
        f.write("\n".join(lines) + "\n")


def flood(h, v):
    hr, vr = math.radians(h), math.radians(v)
    return 3000 * math.cos(hr) ** 3 * math.cos(vr) ** 2 * (1 + 0.3 * math.sin(vr))


def write_typeb():
    v = [10 * i - 90 for i in range(19)]  # -90..90
    h = [10 * i for i in range(10)]       # 0..90, laterally symmetric
    lines = [
        "IESNA:LM-63-2002",
        "[TEST] beamrad synthetic 3",
        "[MANUFAC] beamrad test data (scenes/luminaires/make_luminaires.py)",
        "[LUMINAIRE] Type B floodlight, analytic",
        "TILT=NONE",
        "1 20000 1.0 %d %d 2 2 0.3 0.4 0" % (len(v), len(h)),
        "1.0 1.0 400",
        " ".join("%g" % a for a in v),
        " ".join("%g" % a for a in h),
    ]
    for hh in h:
        lines.append(" ".join("%.4f" % max(0.0, flood(hh, vv)) for vv in v))
    with open(os.path.join(HERE, "flood_typeb.ies"), "w") as f:
        f.write("\n".join(lines) + "\n")


def signal(h, v):
    hr, vr = math.radians(h), math.radians(v)
    return 900 * math.cos(hr) ** 2 * math.cos(vr) ** 4 * (1 + 0.4 * math.sin(vr))


def write_typea():
    v = [10 * i - 90 for i in range(19)]  # -90..90
    h = [10 * i for i in range(10)]       # 0..90, laterally symmetric
    lines = [
        "IESNA:LM-63-2002",
        "[TEST] beamrad synthetic 4",
        "[MANUFAC] beamrad test data (scenes/luminaires/make_luminaires.py)",
        "[LUMINAIRE] Type A signal lamp, analytic",
        "TILT=NONE",
        "1 2000 1.0 %d %d 3 2 0.1 0.15 0" % (len(v), len(h)),
        "1.0 1.0 21",
        " ".join("%g" % a for a in v),
        " ".join("%g" % a for a in h),
    ]
    for hh in h:
        lines.append(" ".join("%.4f" % max(0.0, signal(hh, vv)) for vv in v))
    with open(os.path.join(HERE, "signal_typea.ies"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    write_typea()
    write_typeb()
    write_ies()
    write_ldt()
