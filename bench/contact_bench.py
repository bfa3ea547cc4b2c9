#!/usr/bin/env python3
"""Contact benchmark (issue 15): culling where surfaces touch, side by side in one run.

  python3 bench/contact_bench.py build/apps/beamrad out/contact [--threads 1,2] [--repeat 1]
                                 [--skip-floor] [--renders-only]

For each thread count:
  - display pass on the flush-luminaire room (scenes/contact-flush.obj) and on the same room with
    the luminaire lowered 1 cm (contact-lowered.obj), and on the room whose ceiling is one
    rectangle under the coplanar luminaire (contact-flush-uncut.obj), 512 x 384, 8 x 8 antialiasing:
    --render-mode beams against supersample (time_render_s, uniform regions, shadow rays, and
    the mean relative difference of the two pictures);
  - `beamrad bench` (every --cull mode on one mesh, median of --repeat solves, answers compared
    with none) on the empty flush room (rays cast by --cull pyramids against none), the furnished
    room (contact-furnished.obj), a `beamrad gen office-floor` floor and the bundled office.
Writes OUT/contact.json and prints a table. A second binary (--before) runs the same commands
in the same run, interleaved, for before/after ratios.
"""
import argparse, json, os, subprocess, sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from compare_images import read_pfm  # noqa: E402

SIZE = "512x384"


def run(cmd):
    print("==", " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def render(beamrad, out, tag, scene, mode, threads):
    stats = os.path.join(out, f"{tag}-{mode}.json")
    image = os.path.join(out, f"{tag}-{mode}.pfm")
    run([beamrad, "solve", os.path.join(ROOT, "scenes", scene + ".obj"), "-q", "--threads",
         str(threads), "--max-shots", "40", "-o", os.path.join(out, f"{tag}.ply"), "--stats", stats,
         "--render", image, "--size", SIZE, "--aa-depth", "3", "--render-mode", mode])
    with open(stats) as f:
        s = json.load(f)
    return {"time_render_s": s["time_render_s"], "uniform": s["pixels_uniform_fraction"],
            "shadow_rays": s["render_shadow_rays"], "image": image}


def mean_relative_difference(a, b):
    wa, ha, pa = read_pfm(a)
    wb, hb, pb = read_pfm(b)
    assert (wa, ha) == (wb, hb)
    total, count = 0.0, 0
    for x, y in zip(pa, pb):
        total += abs(x - y) / max(abs(y), 1e-3)
        count += 1
    return total / count


def bench(beamrad, out, tag, scene, threads, repeat, extra=()):
    path = os.path.join(out, f"bench-{tag}.json")
    run([beamrad, "bench", scene, "--modes", "none,beams,pyramids,all", "--repeat", str(repeat),
         "--threads", str(threads), "--json", path, "--quiet", "--no-raw-embree"] + list(extra))
    with open(path) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("beamrad")
    ap.add_argument("out")
    ap.add_argument("--before", help="a second binary to run the same commands with")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--skip-floor", action="store_true")
    ap.add_argument("--renders-only", action="store_true", help="only the display-pass rows")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    floor = os.path.join(args.out, "floor.obj")
    if not (args.skip_floor or args.renders_only):
        run([args.beamrad, "gen", "office-floor", "-o", floor])
    binaries = [("after", args.beamrad)] + ([("before", args.before)] if args.before else [])
    report = {}
    for threads in [int(t) for t in args.threads.split(",")]:
        for name, beamrad in binaries:
            out = os.path.join(args.out, f"{name}-t{threads}")
            os.makedirs(out, exist_ok=True)
            r = {}
            for scene in ("contact-flush", "contact-flush-uncut", "contact-lowered"):
                beams = render(beamrad, out, scene, scene, "beams", threads)
                ss = render(beamrad, out, scene, scene, "supersample", threads)
                r[scene] = {"beams": beams, "supersample": ss,
                            "speedup": ss["time_render_s"] / beams["time_render_s"],
                            "difference": mean_relative_difference(beams["image"], ss["image"])}
            scenes = [("flush", os.path.join(ROOT, "scenes", "contact-flush.obj")),
                      ("furnished", os.path.join(ROOT, "scenes", "contact-furnished.obj")),
                      ("office", os.path.join(ROOT, "scenes", "office.obj"))]
            if not args.skip_floor:
                scenes.append(("floor", floor))
            if args.renders_only:
                scenes = []
            for tag, path in scenes:
                r["bench-" + tag] = bench(beamrad, out, tag, path, threads, args.repeat)
            report[f"{name}-t{threads}"] = r
    with open(os.path.join(args.out, "contact.json"), "w") as f:
        json.dump(report, f, indent=1, default=str)
    for key, r in report.items():
        print(f"## {key}")
        for scene in ("contact-flush", "contact-flush-uncut", "contact-lowered"):
            d = r[scene]
            print(f"  render {scene}: beams {d['beams']['time_render_s']:.2f} s "
                  f"({100 * d['beams']['uniform']:.1f} % uniform, {d['beams']['shadow_rays']} shadow rays), "
                  f"supersample {d['supersample']['time_render_s']:.2f} s: {d['speedup']:.1f}x, "
                  f"mean relative difference {100 * d['difference']:.2f} %")
        for k, v in r.items():
            if not k.startswith("bench-"):
                continue
            print(f"  {k}: " + summarize(v))


def summarize(b):
    """One line from a `beamrad bench` JSON report: median solve time, speedup, rays per mode."""
    parts = []
    for scene in b["scenes"]:
        for m in scene["runs"]:
            embree = m.get("culler", {}).get("rays_embree", m["rays_cast"])
            parts.append(f"{m['mode']} {m['median_s']:.2f} s x{m['speedup_vs_none']:.2f} "
                         f"(rays {m['rays_cast']}, Embree {embree}, "
                         f"diff {m['max_rel_diff_vs_none']:.1e})")
    return "; ".join(parts)


if __name__ == "__main__":
    main()
