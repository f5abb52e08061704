#!/usr/bin/env python3
"""End-to-end throughput and memory benchmark of `landmesh run`.

Generates synthetic town scenes (landmesh synth) of the requested sizes,
runs `landmesh run` on each with the given options and prints, per size:
wall seconds, million input pixels per second, peak resident memory, output
triangles (and the reduction against the grid), thread-seconds per stage,
CPU utilisation, and the most tiles that waited for neighbours at once; then
(unless --no-check) `landmesh check` on the written tiles: cracks,
T-junctions, coverage, and the vertical RMSE and maximum error of the pixels
within 2 sampled pixels of a seam next to the rest.
Each run appends one line to bench/results/pipeline.jsonl (the format of
bench/README.md; --json elsewhere, --no-record for none), which
scripts/compare_bench.py compares.

    bench/pipeline_bench.py [--build build] [--sizes 6000x6000,24480x11570]
                            [--work /tmp/landmesh-bench] [--label TEXT] [--json FILE | --no-record]
                            [--commit ID] [--no-check] [-- extra landmesh run options]
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import time

import bench_results


def run(cmd):
    start = time.monotonic()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.monotonic() - start
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode != 0:
        sys.exit(f"pipeline_bench: {' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()}")
    return wall, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build", help="build folder holding the landmesh binary")
    ap.add_argument("--sizes", default="6000x6000,24480x11570", help="comma-separated WIDTHxHEIGHT list")
    ap.add_argument("--pixel-size", default="0.2", help="metres per pixel of the synthetic scenes")
    ap.add_argument("--work", default="/tmp/landmesh-bench", help="where scenes and outputs go")
    ap.add_argument("--json", default=bench_results.default_path("pipeline"),
                    help="append one JSON line per run to this file (default: bench/results/pipeline.jsonl)")
    ap.add_argument("--no-record", action="store_true", help="append no JSON line")
    ap.add_argument("--commit", default=None,
                    help="commit recorded with each line (default: the build folder's source tree, read with git)")
    ap.add_argument("--no-ortho", action="store_true", help="run without the orthophoto (untextured)")
    ap.add_argument("--label", default="", help="free text stored with each JSON line")
    ap.add_argument("--no-check", action="store_true",
                    help="skip `landmesh check` (the independent check of the written tiles: cracks, coverage, "
                         "vertical error in the seam band vs the rest)")
    ap.add_argument("extra", nargs="*", help="extra options for landmesh run (after --)")
    args = ap.parse_args()
    binary = os.path.join(args.build, "landmesh")
    threads = os.cpu_count() or 1
    for extra in args.extra:
        if extra.startswith("--threads"):
            threads = None
    commit = args.commit if args.commit is not None else bench_results.source_commit(args.build)
    rows = []
    for size in args.sizes.split(","):
        w, h = (int(v) for v in size.lower().split("x"))
        scene = os.path.join(args.work, f"town_{w}x{h}_{args.pixel_size}")
        if not os.path.exists(os.path.join(scene, "dsm.tif")):
            gen_wall, _ = run([binary, "synth", "--out", scene, "--width", str(w), "--height", str(h),
                               "--pixel-size", args.pixel_size])
            print(f"# generated {w}x{h} in {gen_wall:.1f} s", file=sys.stderr)
        out = os.path.join(args.work, f"out_{w}x{h}")
        cmd = [binary, "run", "--quiet", "--force", "--dsm", os.path.join(scene, "dsm.tif"), "--out", out]
        if not args.no_ortho:
            cmd += ["--ortho", os.path.join(scene, "ortho.tif")]
        cmd += args.extra
        wall, cpu = run(cmd)
        with open(os.path.join(out, "report.json")) as f:
            report = json.load(f)
        used_threads = report["options"]["threads"]
        stages = report["seconds"]["per_stage_thread_seconds"]
        row = {
            "label": args.label,
            "width": w, "height": h, "pixel_size": float(args.pixel_size),
            "options": " ".join(args.extra),
            "threads": used_threads,
            "wall_s": round(wall, 3),
            "mpx_per_s": round(w * h / 1e6 / wall, 3),
            "peak_rss_mb": round(report["peak_rss_mb"], 1),
            "triangles_in": report["triangles_in"],
            "triangles_out": report["triangles_out"],
            "reduction_pct": round(100.0 * report["reduction"], 3),
            "max_error_m": round(report["max_error"], 4),
            "rmse_m": round(report["rmse"], 4),
            "cpu_utilisation_pct": round(100.0 * cpu / (wall * used_threads), 1),
            "tiles": report["tiles"]["count"],
            "max_waiting_tiles": report["tiles"]["max_waiting_for_neighbours"],
            "stage_thread_s": {k: round(v, 3) for k, v in stages.items()},
        }
        if not args.no_check:
            # Independent check of the written OBJ tiles (not timed): watertightness,
            # and the vertical error within 2 sampled pixels of a seam vs the rest.
            proc = subprocess.run([binary, "check", "--out", out, "--dsm", os.path.join(scene, "dsm.tif")],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            if proc.returncode != 0:
                sys.exit(f"pipeline_bench: landmesh check failed ({proc.returncode}): {proc.stderr.strip()}")
            c = json.loads(proc.stdout.strip().splitlines()[-1])
            row["check"] = {k: c[k] for k in ["cracks", "t_junctions", "non_manifold_edges", "flipped", "degenerate",
                                              "uncovered", "covered_twice", "rmse_seam", "max_error_seam",
                                              "rmse_interior", "max_error_interior"]}
        rows.append(row)
        if not args.no_record:
            inputs = {"scene": "town", "width": w, "height": h, "pixel_size": float(args.pixel_size),
                      "ortho": not args.no_ortho, "options": row["options"], "threads": used_threads}
            figures = {k: v for k, v in row.items() if k not in ("label", "width", "height", "pixel_size", "options",
                                                                 "threads")}
            bench_results.append(args.json, bench_results.envelope(args.label, inputs, figures, report["version"],
                                                                   commit))
    cols = ["size", "wall s", "Mpx/s", "peak MB", "tris out", "removed %", "max err m", "rmse m", "CPU %",
            "tiles", "waiting", "read", "mesh", "simplify", "cut", "stitch", "texture", "write"]
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for r in rows:
        s = r["stage_thread_s"]
        vals = [f"{r['width']}x{r['height']}", f"{r['wall_s']:.1f}", f"{r['mpx_per_s']:.2f}", f"{r['peak_rss_mb']:.0f}",
                f"{r['triangles_out']}", f"{r['reduction_pct']:.2f}", f"{r['max_error_m']:.3f}", f"{r['rmse_m']:.3f}",
                f"{r['cpu_utilisation_pct']:.0f}", f"{r['tiles']}", f"{r['max_waiting_tiles']}"]
        vals += [f"{s[k]:.1f}" for k in ["read", "mesh", "simplify", "cut", "stitch", "texture", "write"]]
        print("| " + " | ".join(vals) + " |")
    checked = [r for r in rows if "check" in r]
    if checked:
        cols = ["size", "cracks", "T-junctions", "non-manifold", "flipped", "degenerate", "uncovered", "covered twice",
                "seam rmse m", "seam max m", "interior rmse m", "interior max m"]
        print()
        print("| " + " | ".join(cols) + " |")
        print("|" + "---|" * len(cols))
        for r in checked:
            c = r["check"]
            vals = [f"{r['width']}x{r['height']}"] + [str(c[k]) for k in ["cracks", "t_junctions", "non_manifold_edges",
                                                                       "flipped", "degenerate", "uncovered",
                                                                       "covered_twice"]]
            vals += [f"{c[k]:.4f}" for k in ["rmse_seam", "max_error_seam", "rmse_interior", "max_error_interior"]]
            print("| " + " | ".join(vals) + " |")


if __name__ == "__main__":
    main()
