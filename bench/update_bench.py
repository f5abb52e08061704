#!/usr/bin/env python3
"""`landmesh run --update` against a full run: a small change to the DSM, and
what the update recomputes, rewrites and costs.

For each size: a synthetic town (landmesh synth; or, with --scene DIR, the
DSM and orthophoto of DIR, such as a real mosaic), a full run into a folder
(timed: wall and CPU seconds), then for each position a change of CHANGE x CHANGE pixels to a copy
of the DSM (its heights raised by --raise metres with gdal_rasterize -add: a
new building), `landmesh run --update` into the full run's folder (timed),
and a fresh full run on the changed DSM (timed) whose files the updated
folder must equal byte for byte. Positions: inside one tile's core
(`inside`), across a core line (`edge`), across the corner of four cores
(`corner`), and at the raster's north-west corner (`raster-corner`). Prints
a table and appends one JSON line per update to bench/results/update.jsonl
(the format of bench/README.md; --json elsewhere, --no-record for none).

    bench/update_bench.py [--build build] [--sizes 2048x2048,6000x6000 | --scene DIR] [--tile-size 256]
                          [--change 60] [--positions inside,edge,corner,raster-corner]
                          [--work /tmp/landmesh-update-bench] [--label TEXT] [--json FILE | --no-record]
                          [--commit ID] [-- extra landmesh run options]
"""
import argparse
import filecmp
import json
import os
import resource
import shutil
import subprocess
import sys
import time

import bench_results


def run(cmd):
    """Runs cmd; its wall seconds and its CPU seconds (user + system, all threads)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.exit(f"update_bench: {' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def outputs(folder):
    """Relative paths of a run's output files (not report.json, not .landmesh)."""
    files = []
    for root, dirs, names in os.walk(folder):
        dirs[:] = [d for d in dirs if d != ".landmesh"]
        for n in names:
            rel = os.path.relpath(os.path.join(root, n), folder)
            if rel != "report.json":
                files.append(rel)
    return sorted(files)


def snapshot(folder):
    """Modification time (ns) of every output file."""
    return {f: os.stat(os.path.join(folder, f)).st_mtime_ns for f in outputs(folder)}


def same_files(a, b):
    fa, fb = outputs(a), outputs(b)
    if fa != fb:
        return False
    return all(filecmp.cmp(os.path.join(a, f), os.path.join(b, f), shallow=False) for f in fa)


def change_window(position, w, h, tile, change):
    """Top-left pixel of the change for a position name (tile size in pixels)."""
    if position == "inside":  # well inside the core of tile (1, 1)
        return tile + tile // 2 - change // 2, tile + tile // 2 - change // 2
    if position == "edge":  # across the core line between tiles (1, 1) and (1, 2)
        return 2 * tile - change // 2, tile + tile // 2 - change // 2
    if position == "corner":  # across the corner of tiles (1, 1), (1, 2), (2, 1), (2, 2)
        return 2 * tile - change // 2, 2 * tile - change // 2
    if position == "raster-corner":
        return 0, 0
    sys.exit(f"update_bench: unknown position '{position}'")


def raise_block(dsm, x0, y0, size, metres, work):
    """Adds `metres` to the size x size pixels at (x0, y0) of `dsm`, in place."""
    info = json.loads(subprocess.run(["gdalinfo", "-json", dsm], stdout=subprocess.PIPE, text=True, check=True).stdout)
    gt = info["geoTransform"]
    xa, ya = gt[0] + x0 * gt[1], gt[3] + y0 * gt[5]
    xb, yb = gt[0] + (x0 + size) * gt[1], gt[3] + (y0 + size) * gt[5]
    shape = os.path.join(work, "change.csv")
    with open(shape, "w") as f:
        f.write("id,WKT\n")
        f.write(f'1,"POLYGON(({xa} {ya},{xb} {ya},{xb} {yb},{xa} {yb},{xa} {ya}))"\n')
    subprocess.run(["gdal_rasterize", "-q", "-add", "-burn", str(metres), "-l", "change", shape, dsm], check=True,
                   stderr=subprocess.DEVNULL)  # (the vector has no CRS: it is in the raster's)


def scenes(args, binary):
    """(width, height, folder, name) of each scene: the synthetic towns of
    --sizes (made when missing), or the one folder --scene names."""
    if args.scene:
        info = json.loads(subprocess.run(["gdalinfo", "-json", os.path.join(args.scene, "dsm.tif")],
                                         stdout=subprocess.PIPE, text=True, check=True).stdout)
        w, h = info["size"]
        name = os.path.basename(os.path.normpath(args.scene)).split("_")[0]
        return [(w, h, args.scene, name)]
    out = []
    for size in args.sizes.split(","):
        w, h = (int(v) for v in size.lower().split("x"))
        scene = os.path.join(args.work, f"town_{w}x{h}_{args.pixel_size}")
        if not os.path.exists(os.path.join(scene, "dsm.tif")):
            run([binary, "synth", "--out", scene, "--width", str(w), "--height", str(h), "--pixel-size",
                 args.pixel_size])
        out.append((w, h, scene, "town"))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build", help="build folder holding the landmesh binary")
    ap.add_argument("--sizes", default="2048x2048,6000x6000", help="comma-separated WIDTHxHEIGHT list")
    ap.add_argument("--scene", default=None,
                    help="a folder holding dsm.tif and ortho.tif (a real mosaic pipeline_bench.py made, say) "
                         "instead of the synthetic towns of --sizes")
    ap.add_argument("--pixel-size", default="0.2", help="metres per pixel of the synthetic scenes")
    ap.add_argument("--tile-size", type=int, default=256, help="--tile-size of the runs")
    ap.add_argument("--change", type=int, default=60, help="side of the changed square, pixels")
    ap.add_argument("--raise", dest="raise_m", type=float, default=4.0, help="metres added to the changed pixels")
    ap.add_argument("--positions", default="inside,edge,corner,raster-corner")
    ap.add_argument("--work", default="/tmp/landmesh-update-bench", help="where scenes and outputs go")
    ap.add_argument("--json", default=bench_results.default_path("update"),
                    help="append one JSON line per update to this file (default: bench/results/update.jsonl)")
    ap.add_argument("--no-record", action="store_true", help="append no JSON line")
    ap.add_argument("--commit", default=None, help="commit recorded with each line (default: the build's source tree)")
    ap.add_argument("--label", default="", help="free text stored with each JSON line")
    ap.add_argument("extra", nargs="*", help="extra options for landmesh run (after --)")
    args = ap.parse_args()
    binary = os.path.join(args.build, "landmesh")
    version = subprocess.run([binary, "--version"], stdout=subprocess.PIPE, text=True).stdout.split()[-1]
    commit = args.commit if args.commit is not None else bench_results.source_commit(args.build)
    threads = os.cpu_count() or 1
    print("| size | position | full s (CPU s) | update s (CPU s) | update / full, wall (CPU) | hash s | rounds | "
          "leaf tiles rewritten | files rewritten | recomputed (inputs / seam / parent) | identical to a fresh run |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for w, h, scene, name in scenes(args, binary):
        for position in args.positions.split(","):
            work = os.path.join(args.work, f"{name}_{w}x{h}_{position}")
            shutil.rmtree(work, ignore_errors=True)
            os.makedirs(work)
            dsm, ortho = os.path.join(work, "dsm.tif"), os.path.join(scene, "ortho.tif")
            shutil.copyfile(os.path.join(scene, "dsm.tif"), dsm)
            common = ["run", "--quiet", "--tile-size", str(args.tile_size), "--dsm", dsm, "--ortho", ortho] + args.extra
            # The same folder name in both (index.html holds it).
            updated, fresh = os.path.join(work, "updated", "out"), os.path.join(work, "fresh", "out")
            full, full_cpu = run([binary] + common + ["--out", updated])
            before = snapshot(updated)
            x0, y0 = change_window(position, w, h, args.tile_size, args.change)
            raise_block(dsm, x0, y0, args.change, args.raise_m, work)
            update, update_cpu = run([binary] + common + ["--out", updated, "--update"])
            after = snapshot(updated)
            full_after, full_after_cpu = run([binary] + common + ["--out", fresh])
            identical = same_files(updated, fresh)
            rewritten = sorted(f for f in after if before.get(f) != after[f])
            leaves = sorted({os.path.splitext(os.path.basename(f))[0] for f in rewritten
                             if f.startswith("tiles/") and f.count("/") == 1})
            with open(os.path.join(updated, "report.json")) as f:
                report = json.load(f)
            u = report.get("update", {})
            reasons = u.get("recomputed", {})
            base, base_cpu = (full + full_after) / 2, (full_cpu + full_after_cpu) / 2
            print(f"| {w} x {h} | {position} | {full:.2f} / {full_after:.2f} ({base_cpu:.2f}) | {update:.2f} "
                  f"({update_cpu:.2f}) | {update / base:.3f} ({update_cpu / base_cpu:.3f}) | "
                  f"{u.get('hash_seconds', 0):.2f} | {u.get('rounds', 0)} | {len(leaves)} | {len(rewritten)} | "
                  f"{reasons.get('inputs', 0)} / {reasons.get('seam', 0)} / {reasons.get('parent', 0)} | "
                  f"{'yes' if identical else 'NO'} |")
            if args.no_record:
                if not identical:
                    sys.exit(f"update_bench: the updated folder {updated} differs from a fresh run {fresh}")
                continue
            pixel = float(args.pixel_size) if name == "town" else None
            inputs = {"scene": name, "width": w, "height": h, "pixel_size": pixel,
                      "tile_size": args.tile_size, "change_px": args.change, "raise_m": args.raise_m,
                      "position": position, "threads": threads, "options": args.extra}
            figures = {"full_s": full, "full_after_s": full_after, "update_s": update, "update_over_full": update / base,
                       "full_cpu_s": full_cpu, "full_after_cpu_s": full_after_cpu, "update_cpu_s": update_cpu,
                       "update_over_full_cpu": update_cpu / base_cpu,
                       "hash_s": u.get("hash_seconds"), "rounds": u.get("rounds"), "leaf_tiles_rewritten": len(leaves),
                       "files_rewritten": len(rewritten), "files_total": len(after), "recomputed": reasons,
                       "identical_to_fresh_run": identical, "tiles": report.get("tiles", {}).get("count")}
            bench_results.append(args.json, bench_results.envelope(args.label, inputs, figures, version, commit))
            if not identical:
                sys.exit(f"update_bench: the updated folder {updated} differs from a fresh run {fresh}")


if __name__ == "__main__":
    main()
