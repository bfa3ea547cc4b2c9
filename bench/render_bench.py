#!/usr/bin/env python3
"""Display-pass benchmark: --render-mode beams against supersample (issue #5, req. 5).

Renders the bundled office at 1024 x 768 with 8 x 8 antialiasing (--aa-depth 3)
in both modes, REPEAT times each, interleaved, and times the render alone
(time_render_s from the statistics: the solve before it is the same in both).
The error of each picture is measured against a 32 x 32 supersampled reference
(--aa-depth 5), rendered on a few crop windows (--render-crop) because the whole
reference would cost 16 times the supersample run. Writes OUT/render.json;
bench/write_benchmarks_md.py turns it into a section of docs/BENCHMARKS.md.

  python3 bench/render_bench.py build/apps/beamrad out/bench [--repeat 3] [--threads 0]
"""
import argparse, datetime, json, os, statistics, subprocess, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from compare_images import read_pfm, srgb8  # noqa: E402

SIZE = (1024, 768)
DEPTH = 3
REFERENCE_DEPTH = 5
# Windows (x, y, w, h) with walls, the door and the partition's edges, the desk, its shadow.
CROPS = [(448, 336, 128, 96), (96, 560, 128, 96), (640, 560, 128, 96), (256, 160, 128, 96)]


def solve(beamrad, out, name, mode, depth, threads, crop=None, extra=()):
    stats = os.path.join(out, f"render-{name}.json")
    image = os.path.join(out, f"render-{name}.pfm")
    cmd = [beamrad, "solve", "-q", "--threads", str(threads), "-o", os.path.join(out, "render-office.vtp"),
           "--stats", stats, "--render", image, "--size", f"{SIZE[0]}x{SIZE[1]}",
           "--aa-depth", str(depth), "--render-mode", mode]
    if crop:
        cmd += ["--render-crop", ",".join(map(str, crop))]
    cmd += list(extra)
    if mode != "supersample" or depth == DEPTH:
        cmd += ["--render", os.path.join(out, f"render-{name}.png")]
    print("==", " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, check=True)
    with open(stats) as f:
        return json.load(f), image


def errors(images, references):
    """RMSE of linear radiance and of 8-bit sRGB over every reference window."""
    out = {}
    for name, (path, exposure) in images.items():
        w, h, img = read_pfm(path)
        se = se8 = total = 0.0
        n = 0
        for ref_path, (x0, y0, cw, ch) in references:
            _, _, ref = read_pfm(ref_path)
            for y in range(y0, y0 + ch):
                row = (h - 1 - y) * w
                for x in range(x0, x0 + cw):
                    i = 3 * (row + x)
                    for k in range(3):
                        d = img[i + k] - ref[i + k]
                        se += d * d
                        d8 = srgb8(img[i + k], exposure) - srgb8(ref[i + k], exposure)
                        se8 += d8 * d8
                        total += ref[i + k]
                        n += 1
        rmse = (se / n) ** 0.5
        out[name] = {"rmse": rmse, "rmse_relative": rmse / (total / n), "rmse_srgb8": (se8 / n) ** 0.5,
                     "pixels": n // 3}
    return out


def git_commit():
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=HERE, check=True).stdout.strip()
    except Exception:
        return "unknown"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("beamrad")
    ap.add_argument("out")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    # name: (--render-mode, extra options)
    variants = {"beams": ("beams", []), "beams-refine0": ("beams", ["--penumbra-refine", "0"]),
                "supersample": ("supersample", [])}
    runs = {name: [] for name in variants}
    images = {}
    for _ in range(args.repeat):
        for mode, (render_mode, extra) in variants.items():
            stats, image = solve(args.beamrad, args.out, mode, render_mode, DEPTH, args.threads, extra=extra)
            runs[mode].append(stats)
            images[mode] = (image, stats["render_exposure"])
    references = []
    for i, crop in enumerate(CROPS):
        _, image = solve(args.beamrad, args.out, f"reference-{i}", "supersample", REFERENCE_DEPTH,
                         args.threads, crop)
        references.append((image, crop))
    report = {
        "commit": git_commit(), "date": datetime.date.today().isoformat(),
        "scene": "scenes/office.obj", "size": list(SIZE), "aa_depth": DEPTH,
        "reference_aa_depth": REFERENCE_DEPTH, "crops": CROPS, "repeat": args.repeat,
        "threads": runs["beams"][0]["threads"], "modes": {},
        "errors": errors(images, references),
    }
    for mode, stats in runs.items():
        times = [s["time_render_s"] for s in stats]
        report["modes"][mode] = {
            "times_s": times, "median_s": statistics.median(times),
            "render_rays": stats[0]["render_rays"], "primary_rays": stats[0]["render_primary_rays"],
            "shadow_rays": stats[0]["render_shadow_rays"],
            "shadow_pyramids": stats[0]["render_shadow_pyramids"],
            "pixels_uniform_fraction": stats[0]["pixels_uniform_fraction"],
            "options": " ".join(["--render-mode", variants[mode][0]] + variants[mode][1]),
        }
    report["speedup"] = report["modes"]["supersample"]["median_s"] / report["modes"]["beams"]["median_s"]
    with open(os.path.join(args.out, "render.json"), "w") as f:
        json.dump(report, f, indent=2)
    print(json.dumps({"speedup": report["speedup"], "errors": report["errors"]}, indent=2))


if __name__ == "__main__":
    main()
