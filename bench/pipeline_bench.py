#!/usr/bin/env python3
"""End-to-end throughput and memory benchmark of `landmesh run`.

Scenes (--scenes):
  town         the synthetic town (landmesh synth, 0.2 m, --pixel-size)
  bresse       IGN LiDAR HD DSM of a village with its RGB image
  montpellier  IGN LiDAR HD DSM of dense city blocks
  ahn          AHN lidar DSM of woodland, ponds (nodata) and houses
The real ones are the samples of ../shared/data (--data; read in place),
mirror-tiled to each size by make_real_mosaic (built with the benchmarks),
delivered as surveys are (--delivery): `geotiff`, one DEFLATE Float32 DSM
and one JPEG YCbCr orthophoto, tiled 512; `vrt`, VRT mosaics of 2000 x 2000
tiles (tiled 256). Montpellier and AHN have no colour: their orthophoto is
synthesised from the surface (see bench/make_real_mosaic.cpp). Generated
rasters are kept under --work and made again only when missing.

Per run it prints wall seconds, million input pixels per second, peak
resident memory, output triangles (and the reduction against the grid),
thread-seconds per stage, CPU utilisation, the most tiles that waited for
neighbours at once, and (unless --no-check) `landmesh check` on the written
tiles: cracks, T-junctions, coverage, and the vertical RMSE and maximum error
within 2 sampled pixels of a seam next to the rest.

--count-decodes records how many compressed blocks of the DSM and the
orthophoto each run decoded (libtiff calls, counted by a preloaded
library), beside the files' block counts (`gdalinfo`: blocks across x down).

--hmm PATH runs that hmm binary (greedy insertion, one thread) on the same
raster, GeoTIFF delivery, up to --hmm-max-mpx million pixels, at landmesh's
triangle count, and prints its time, RMSE and maximum error beside
landmesh's, both measured by mesh_error at every valid DSM pixel.

Each run appends one line to bench/results/pipeline.jsonl (the format of
bench/README.md; --json elsewhere, --no-record for none), which
scripts/compare_bench.py compares.

    bench/pipeline_bench.py [--build build] [--sizes 6000x6000,24480x11570]
                            [--scenes town,bresse,montpellier,ahn] [--delivery geotiff,vrt]
                            [--work DIR] [--data ../shared/data] [--hmm PATH]
                            [--count-decodes] [--label TEXT] [--json FILE | --no-record] [--commit ID]
                            [--no-check]
                            [-- extra landmesh run options]
"""
import argparse
import json
import os
import re
import resource
import subprocess
import sys
import time

import bench_results

HERE = os.path.dirname(os.path.abspath(__file__))

# Real scenes: DSM and (optional) RGB image under --data.
REAL = {
    "bresse": ("ign-bresse-village/dsm_050cm_filled.tif", "ign-bresse-village/ortho_rgb_050cm_filled.tif"),
    "montpellier": ("ign-montpellier-centre/dsm_050cm_filled.tif", None),
    "ahn": ("ahn-lidar-crop/dsm_050cm.tif", None),
}
STAGES = ["read", "mesh", "simplify", "cut", "stitch", "texture", "write"]


def run(cmd, capture=False, env=None):
    start = time.monotonic()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          env=dict(os.environ, **env) if env else None)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.monotonic() - start
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode != 0:
        sys.exit(f"pipeline_bench: {' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()}")
    return (wall, cpu, proc.stdout) if capture else (wall, cpu)


def last_json(text):
    return json.loads(text.strip().splitlines()[-1])


def town_input(args, binary, w, h):
    scene = os.path.join(args.work, f"town_{w}x{h}_{args.pixel_size}")
    if not os.path.exists(os.path.join(scene, "dsm.tif")):
        gen_wall, _ = run([binary, "synth", "--out", scene, "--width", str(w), "--height", str(h),
                           "--pixel-size", args.pixel_size])
        print(f"# generated town {w}x{h} in {gen_wall:.1f} s", file=sys.stderr)
    return os.path.join(scene, "dsm.tif"), os.path.join(scene, "ortho.tif")


def real_input(args, name, w, h, delivery):
    dsm_src, ortho_src = REAL[name]
    folder = os.path.join(args.work, f"{name}_{w}x{h}")
    if not os.path.exists(os.path.join(folder, "ortho.vrt")):
        tool = os.path.join(args.build, "bench", "make_real_mosaic")
        cmd = [tool, "--dsm", os.path.join(args.data, dsm_src), "--width", str(w), "--height", str(h), "--out", folder]
        cmd += ["--ortho", os.path.join(args.data, ortho_src)] if ortho_src else ["--ortho-from-surface"]
        gen_wall, _ = run(cmd)
        print(f"# generated {name} {w}x{h} in {gen_wall:.1f} s", file=sys.stderr)
    ext = "tif" if delivery == "geotiff" else "vrt"
    return os.path.join(folder, f"dsm.{ext}"), os.path.join(folder, f"ortho.{ext}")


def hmm_compare(args, dsm, out, triangles):
    """hmm at `triangles` on `dsm`, and both meshes' errors (mesh_error)."""
    tool = os.path.join(args.build, "bench", "mesh_error")
    png = os.path.join(args.work, "hmm_heights.png")
    _, _, text = run([tool, "png", "--dsm", dsm, "--out", png], capture=True)
    scale = last_json(text)
    stl = os.path.join(args.work, "hmm_mesh.stl")
    wall, cpu, text = run([args.hmm, png, stl, "-z", f"{scale['zscale']:.6f}", "-e", "0", "-t", str(triangles)],
                          capture=True)
    tri = re.search(r"triangulating\.\.\. ([0-9.e+-]+)s", text)
    _, _, text = run([tool, "error", "--dsm", dsm, "--stl", stl, "--zmin", str(scale["zmin"]),
                      "--pixel", str(scale["pixel"])], capture=True)
    hmm_err = last_json(text)
    _, _, text = run([tool, "error", "--dsm", dsm, "--landmesh-out", out], capture=True)
    own = last_json(text)
    os.remove(stl)
    os.remove(png)
    return {"hmm_wall_s": round(wall, 3), "hmm_cpu_s": round(cpu, 3),
            "hmm_triangulate_s": round(float(tri.group(1)), 3) if tri else None,
            "hmm_triangles": hmm_err["triangles"], "hmm_rmse_m": round(hmm_err["rmse"], 4),
            "hmm_max_error_m": round(hmm_err["max"], 4),
            "landmesh_rmse_m": round(own["rmse"], 4), "landmesh_max_error_m": round(own["max"], 4),
            "landmesh_uncovered": own["uncovered"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build", help="build folder holding the landmesh binary and bench/ tools")
    ap.add_argument("--sizes", default="6000x6000,24480x11570", help="comma-separated WIDTHxHEIGHT list")
    ap.add_argument("--scenes", default="town,bresse,montpellier,ahn", help="comma-separated scenes (see above)")
    ap.add_argument("--delivery", default="geotiff,vrt", help="real scenes as geotiff, vrt or both")
    ap.add_argument("--pixel-size", default="0.2", help="metres per pixel of the synthetic town")
    ap.add_argument("--data", default=os.path.join(HERE, "..", "..", "shared", "data"),
                    help="folder of the real samples (default: ../shared/data beside the checkout)")
    ap.add_argument("--work", default="/tmp/landmesh-bench", help="where generated inputs and outputs go")
    ap.add_argument("--hmm", default=None, help="an hmm binary to run on the same rasters (reference)")
    ap.add_argument("--count-decodes", action="store_true",
                    help="count the compressed blocks each run decodes (preloads build/bench/libdecode_counter.so)")
    ap.add_argument("--hmm-max-mpx", type=float, default=40.0, help="largest raster (million pixels) given to hmm")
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
    scenes = [s for s in args.scenes.split(",") if s]
    for s in scenes:
        if s != "town" and s not in REAL:
            sys.exit(f"pipeline_bench: --scenes {s}: not one of town, {', '.join(REAL)}")
    deliveries = [d for d in args.delivery.split(",") if d]
    for d in deliveries:
        if d not in ("geotiff", "vrt"):
            sys.exit(f"pipeline_bench: --delivery {d}: not geotiff or vrt")
    if any(s in REAL for s in scenes) and not os.path.isdir(args.data):
        sys.exit(f"pipeline_bench: --data {args.data}: no such folder (the real samples)")
    if args.hmm and not os.access(args.hmm, os.X_OK):
        sys.exit(f"pipeline_bench: --hmm {args.hmm}: not an executable")
    os.makedirs(args.work, exist_ok=True)
    commit = args.commit if args.commit is not None else bench_results.source_commit(args.build)
    rows = []
    for size in args.sizes.split(","):
        w, h = (int(v) for v in size.lower().split("x"))
        for scene in scenes:
            for delivery in (["geotiff"] if scene == "town" else deliveries):
                if scene == "town":
                    dsm, ortho = town_input(args, binary, w, h)
                    name, pixel = "town", float(args.pixel_size)
                else:
                    dsm, ortho = real_input(args, scene, w, h, delivery)
                    name, pixel = f"{scene} {delivery}", 0.5
                out = os.path.join(args.work, f"out_{scene}_{delivery}_{w}x{h}")
                cmd = [binary, "run", "--quiet", "--force", "--dsm", dsm, "--out", out]
                if not args.no_ortho:
                    cmd += ["--ortho", ortho]
                cmd += args.extra
                env, counts = None, os.path.join(args.work, "decodes.json")
                if args.count_decodes:
                    env = {"LD_PRELOAD": os.path.abspath(os.path.join(args.build, "bench", "libdecode_counter.so")),
                           "LANDMESH_DECODE_COUNT_FILE": counts}
                wall, cpu = run(cmd, env=env)
                with open(os.path.join(out, "report.json")) as f:
                    report = json.load(f)
                used_threads = report["options"]["threads"]
                row = {
                    "name": name,
                    "width": w, "height": h,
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
                    "stage_thread_s": {k: round(v, 3)
                                       for k, v in report["seconds"]["per_stage_thread_seconds"].items()},
                }
                if args.count_decodes:
                    with open(counts) as f:
                        decoded = json.load(f)
                    row["decoded_blocks"] = {
                        "dsm": sum(v for k, v in decoded.items() if os.path.basename(k).startswith("dsm")),
                        "ortho": sum(v for k, v in decoded.items() if os.path.basename(k).startswith("ortho"))}
                if not args.no_check:
                    # Independent check of the written OBJ tiles (not timed): watertightness,
                    # and the vertical error within 2 sampled pixels of a seam vs the rest.
                    _, _, text = run([binary, "check", "--out", out, "--dsm", dsm], capture=True)
                    c = last_json(text)
                    row["check"] = {k: c[k] for k in ["cracks", "t_junctions", "non_manifold_edges", "flipped",
                                                      "degenerate", "uncovered", "covered_twice", "rmse_seam",
                                                      "max_error_seam", "rmse_interior", "max_error_interior"]}
                if args.hmm and delivery == "geotiff" and w * h <= args.hmm_max_mpx * 1e6:
                    row["hmm"] = hmm_compare(args, dsm, out, report["triangles_out"])
                rows.append(row)
                if not args.no_record:
                    inputs = {"scene": scene, "width": w, "height": h, "pixel_size": pixel,
                              "ortho": not args.no_ortho, "options": " ".join(args.extra), "threads": used_threads}
                    if scene != "town":
                        inputs.update({"delivery": delivery, "source": REAL[scene][0]})
                    figures = {k: v for k, v in row.items() if k not in ("name", "width", "height")}
                    bench_results.append(args.json, bench_results.envelope(args.label, inputs, figures,
                                                                           report["version"], commit))
                print(f"# {name} {w}x{h}: {wall:.1f} s", file=sys.stderr)
    print_tables(rows)


def print_tables(rows):
    # globe: 3D Tiles' vertices through PROJ into their tiles' frames (only with 3dtiles).
    stages = STAGES + (["globe"] if any(r["stage_thread_s"].get("globe", 0) > 0 for r in rows) else [])
    cols = ["input", "size", "wall s", "Mpx/s", "peak MB", "tris out", "removed %", "max err m", "rmse m", "CPU %",
            "tiles", "waiting"] + stages
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for r in rows:
        s = r["stage_thread_s"]
        vals = [r["name"], f"{r['width']}x{r['height']}", f"{r['wall_s']:.1f}", f"{r['mpx_per_s']:.2f}",
                f"{r['peak_rss_mb']:.0f}", f"{r['triangles_out']}", f"{r['reduction_pct']:.2f}",
                f"{r['max_error_m']:.3f}", f"{r['rmse_m']:.3f}", f"{r['cpu_utilisation_pct']:.0f}", f"{r['tiles']}",
                f"{r['max_waiting_tiles']}"]
        vals += [f"{s.get(k, 0):.1f}" for k in stages]
        print("| " + " | ".join(vals) + " |")
    checked = [r for r in rows if "check" in r]
    if checked:
        cols = ["input", "size", "cracks", "T-junctions", "non-manifold", "flipped", "degenerate", "uncovered",
                "covered twice", "seam rmse m", "seam max m", "interior rmse m", "interior max m"]
        print()
        print("| " + " | ".join(cols) + " |")
        print("|" + "---|" * len(cols))
        for r in checked:
            c = r["check"]
            vals = [r["name"], f"{r['width']}x{r['height']}"]
            vals += [str(c[k]) for k in ["cracks", "t_junctions", "non_manifold_edges", "flipped", "degenerate",
                                         "uncovered", "covered_twice"]]
            vals += [f"{c[k]:.4f}" for k in ["rmse_seam", "max_error_seam", "rmse_interior", "max_error_interior"]]
            print("| " + " | ".join(vals) + " |")
    compared = [r for r in rows if "hmm" in r]
    if compared:
        cols = ["input", "size", "triangles", "landmesh s", "hmm s (triangulate)", "landmesh / hmm time",
                "RMSE landmesh / hmm m", "max landmesh / hmm m"]
        print()
        print("| " + " | ".join(cols) + " |")
        print("|" + "---|" * len(cols))
        for r in compared:
            m = r["hmm"]
            hmm_s = m["hmm_triangulate_s"] if m["hmm_triangulate_s"] is not None else m["hmm_wall_s"]
            vals = [r["name"], f"{r['width']}x{r['height']}", f"{r['triangles_out']} / {m['hmm_triangles']}",
                    f"{r['wall_s']:.1f}", f"{m['hmm_wall_s']:.1f} ({hmm_s:.1f})", f"{r['wall_s'] / hmm_s:.2f}",
                    f"{m['landmesh_rmse_m']:.3f} / {m['hmm_rmse_m']:.3f}",
                    f"{m['landmesh_max_error_m']:.2f} / {m['hmm_max_error_m']:.2f}"]
            print("| " + " | ".join(vals) + " |")


if __name__ == "__main__":
    main()
