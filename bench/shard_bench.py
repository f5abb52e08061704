#!/usr/bin/env python3
"""What sharding costs, measured on this machine, and what it buys, modelled.

Runs a synthetic town (landmesh synth) once on one machine, then as N shards
(`landmesh run --shard K/N`, separate processes) followed by `landmesh
finish`, in two ways: all N shards started at once (as a job array's tasks
run), and one after another (the worst case for seams: the first shards
find no neighbour's parked seams and mesh their halo themselves). It checks
that every output file has the one-machine run's bytes, and reports the
total CPU seconds (user + system of every process) against the one-machine
run's: the overhead of sharding. Every process runs one thread (so that
the totals compare work, not oneTBB's idle spinning on a loaded machine),
and, like the runbooks' jobs (scripts/slurm/landmesh.sbatch,
deploy/kubernetes), with glibc's heap on transparent huge pages
(GLIBC_TUNABLES=glibc.malloc.hugetlb=1: a process then faults in its
working set in about 3 000 pages instead of 25 000); --plain leaves the
environment as it is. Modes are interleaved with a second one-machine run,
whose mean is the reference.

From the measured CPU per tile, the halo's share of a tile's work and
finish's cost, it then models the makespan of a large region (default
2 x 10^12 pixels, as the French LiDAR HD surface model at 0.5 m) on M
two-core machines, each running one shard: the longest shard (its tiles,
its halo meshed or read, as `landmesh plan --shards M` splits the region)
plus finish (its per-tile bookkeeping, and with 3D Tiles the parents above
the shard blocks, built on one machine).

Each measurement appends one JSON line to bench/results/shards.jsonl
(bench/README.md; --json elsewhere, --no-record for none).

    bench/shard_bench.py [--build build] [--size 6000x6000] [--shards 4] [--formats vrml,obj]
                         [--region-pixels 2e12] [--machines 100,1000] [--work DIR] [--label TEXT]
                         [--json FILE | --no-record]
"""
import argparse
import filecmp
import json
import math
import os
import resource
import shutil
import subprocess
import sys
import time

import bench_results


def cpu_of_children():
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def run_all(cmds):
    """Starts every command at once; returns (wall seconds, CPU seconds of them all)."""
    cpu0, t0 = cpu_of_children(), time.monotonic()
    procs = [subprocess.Popen(c, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for c in cmds]
    for c, p in zip(cmds, procs):
        _, err = p.communicate()
        if p.returncode != 0:
            sys.exit(f"shard_bench: {' '.join(c)} failed ({p.returncode}): {err.strip()}")
    return time.monotonic() - t0, cpu_of_children() - cpu0


def run_each(cmds):
    wall = cpu = 0.0
    for c in cmds:
        w, u = run_all([c])
        wall += w
        cpu += u
    return wall, cpu


def same_outputs(a, b):
    """Whether two output folders hold the same files with the same bytes (report.json, .landmesh aside)."""
    def walk(root):
        out = {}
        for d, dirs, files in os.walk(root):
            dirs[:] = [x for x in dirs if x != ".landmesh"]
            for f in files:
                rel = os.path.relpath(os.path.join(d, f), root)
                if rel != "report.json":
                    out[rel] = os.path.join(d, f)
        return out
    fa, fb = walk(a), walk(b)
    return fa.keys() == fb.keys() and all(filecmp.cmp(fa[k], fb[k], shallow=False) for k in fa)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--size", default="6000x6000", help="WIDTHxHEIGHT of the synthetic town")
    ap.add_argument("--pixel-size", default="0.2")
    ap.add_argument("--shards", type=int, default=4)
    ap.add_argument("--formats", default="vrml,obj")
    ap.add_argument("--region-pixels", type=float, default=2e12, help="the modelled region's pixels")
    ap.add_argument("--machines", default="100,1000", help="machine counts to model (two cores each)")
    ap.add_argument("--work", default="/tmp/landmesh-shard-bench")
    ap.add_argument("--label", default="")
    ap.add_argument("--json", default=bench_results.default_path("shards"))
    ap.add_argument("--no-record", action="store_true")
    ap.add_argument("--commit", default=None)
    ap.add_argument("--plain", action="store_true", help="no GLIBC_TUNABLES (the runbooks set it)")
    ap.add_argument("--repeat", type=int, default=2, help="interleaved repetitions (medians are reported)")
    args = ap.parse_args()
    if not args.plain:
        os.environ["GLIBC_TUNABLES"] = "glibc.malloc.hugetlb=1"
    binary = os.path.join(args.build, "landmesh")
    commit = args.commit if args.commit is not None else bench_results.source_commit(args.build)
    cores = os.cpu_count() or 1
    machine_cores = 2  # the modelled machines'
    w, h = (int(v) for v in args.size.lower().split("x"))
    scene = os.path.join(args.work, f"town_{w}x{h}_{args.pixel_size}")
    if not os.path.exists(os.path.join(scene, "dsm.tif")):
        subprocess.run([binary, "synth", "--out", scene, "--width", str(w), "--height", str(h),
                        "--pixel-size", args.pixel_size], check=True, stderr=subprocess.DEVNULL)
    base = [binary, "run", "--quiet", "--dsm", os.path.join(scene, "dsm.tif"), "--ortho",
            os.path.join(scene, "ortho.tif"), "--formats", args.formats]
    n = args.shards

    def folder(name):
        path = os.path.join(args.work, name, "out")  # the same last name: index.html carries it
        shutil.rmtree(os.path.dirname(path), ignore_errors=True)
        return path

    def one_machine(name):
        out = folder(name)
        wall, cpu = run_all([base + ["--out", out, "--threads", "1"]])
        return out, wall, cpu

    def sharded(name, at_once):
        out = folder(name)
        cmds = [base + ["--out", out, "--threads", "1", "--shard", f"{k}/{n}"] for k in range(n)]
        wall, cpu = (run_all if at_once else run_each)(cmds)
        fwall, fcpu = run_all([[binary, "finish", "--quiet", "--threads", "1", "--out", out]])
        with open(os.path.join(out, "report.json")) as f:
            report = json.load(f)
        return out, wall, cpu, fwall, fcpu, report

    def seams_parked(done):
        """The shards again, one after another, into a copy of `done` that keeps every parked seam
        but no tile, manifest or state: what sharding costs when no halo tile is meshed."""
        out = folder("seams_parked")
        shutil.copytree(done, out)
        for k in range(n):
            shard_dir = os.path.join(out, ".landmesh", "shards", str(k))
            for name in ("state.json", "manifest.jsonl", "run.json"):
                if os.path.exists(os.path.join(shard_dir, name)):
                    os.remove(os.path.join(shard_dir, name))
        shutil.rmtree(os.path.join(out, "tiles"))
        for name in ("report.json", "scene.wrl", "tileset.json", "index.html", "preview.png"):
            if os.path.exists(os.path.join(out, name)):
                os.remove(os.path.join(out, name))
        cmds = [base + ["--out", out, "--threads", "1", "--shard", f"{k}/{n}"] for k in range(n)]
        wall, cpu = run_each(cmds)
        fwall, fcpu = run_all([[binary, "finish", "--quiet", "--threads", "1", "--out", out]])
        with open(os.path.join(out, "report.json")) as f:
            report = json.load(f)
        return out, wall, cpu, fwall, fcpu, report

    # Interleaved: one machine, all at once, one machine, one after another, with every seam parked.
    one_runs, samples = [], {"at_once": [], "one_after_another": [], "seams_parked": []}
    for _ in range(args.repeat):
        one_runs.append(one_machine("one"))
        samples["at_once"].append(sharded("at_once", True))
        one_runs.append(one_machine("one"))
        samples["one_after_another"].append(sharded("one_after_another", False))
        samples["seams_parked"].append(seams_parked(samples["one_after_another"][-1][0]))
    # Each mode's run with the median total CPU.
    runs = {m: sorted(v, key=lambda r: r[2] + r[4])[len(v) // 2] for m, v in samples.items()}
    one_a, wall_a, cpu_a = one_runs[0]
    one_cpus = sorted(r[2] for r in one_runs)
    with open(os.path.join(one_a, "report.json")) as f:
        one_report = json.load(f)
    one_cpu = one_cpus[len(one_cpus) // 2] if len(one_cpus) % 2 else sum(one_cpus[len(one_cpus) // 2 - 1:][:2]) / 2
    tiles = one_report["tiles"]["count"]
    stages = one_report["seconds"]["per_stage_thread_seconds"]
    all_stages = sum(stages.values())
    # A halo tile goes through read, mesh, simplify and cut only.
    halo_share = sum(stages[s] for s in ("read", "mesh", "simplify", "cut")) / all_stages
    lod_thread_s = sum(l["thread_seconds"]["all"] for l in one_report.get("lod_levels", []))
    parents = sum(l["tiles"] for l in one_report.get("lod_levels", []))
    leaf_thread_s = all_stages
    inputs = {"scene": "town", "width": w, "height": h, "pixel_size": float(args.pixel_size), "shards": n,
              "formats": args.formats, "tiles": tiles, "threads_per_process": 1,
              "glibc_tunables": os.environ.get("GLIBC_TUNABLES", "")}
    print(f"# {w} x {h} town, {tiles} tiles, {n} shards, formats {args.formats}, {cores} cores, one thread per "
          f"process, GLIBC_TUNABLES={os.environ.get('GLIBC_TUNABLES', '')!r}")
    print("one machine: " + ", ".join(f"{r[1]:.1f} s wall / {r[2]:.2f} CPU s" for r in one_runs) +
          f" (median {one_cpu:.2f} CPU s)")
    modes = {}
    for mode, (out, wall, cpu, fwall, fcpu, report) in runs.items():
        shards = report["shards"]
        total = cpu + fcpu
        modes[mode] = {
            "identical": same_outputs(one_a, out),
            "wall_s": round(wall + fwall, 2), "cpu_s": round(total, 2), "finish_cpu_s": round(fcpu, 2),
            "overhead": round(total / one_cpu - 1, 4),
            "halo_computed": sum(s["halo_computed"] for s in shards), "halo_read": sum(s["halo_read"] for s in shards),
            "shards": [{"tiles": s["tiles"], "seconds": round(s["seconds"], 2), "cpu_s": round(s["cpu_seconds"], 2),
                        "halo_computed": s["halo_computed"], "halo_read": s["halo_read"]} for s in shards],
        }
        m = modes[mode]
        m["cpu_s_all"] = [round(r[2] + r[4], 2) for r in samples[mode]]
        print(f"{n} shards {mode.replace('_', ' ')}: {m['wall_s']:.1f} s wall, {m['cpu_s']:.2f} CPU s "
              f"(finish {m['finish_cpu_s']:.2f}; all: {m['cpu_s_all']}), overhead {100 * m['overhead']:+.1f} %, halo "
              f"{m['halo_computed']} meshed / {m['halo_read']} read, same bytes: {m['identical']}")
    figures = {"one_machine_cpu_s": [round(r[2], 2) for r in one_runs],
               "one_machine_wall_s": [round(r[1], 2) for r in one_runs], "one_machine_cpu_s_median": round(one_cpu, 3),
               "halo_share_of_tile": round(halo_share, 3), **modes}

    # The model. Per leaf tile: the one-machine run's CPU without its parents' share.
    cpu_per_tile = one_cpu * leaf_thread_s / (leaf_thread_s + lod_thread_s) / tiles
    cpu_per_parent = one_cpu * lod_thread_s / (leaf_thread_s + lod_thread_s) / parents if parents else 0.0
    at_once = modes["at_once"]
    read_share = at_once["halo_read"] / max(1, at_once["halo_read"] + at_once["halo_computed"])
    # finish's own cost: per tile (manifests, preview), and the parents above the blocks.
    def shard_plan(dsm, count):
        return json.loads(subprocess.run([binary, "plan", "--dsm", dsm, "--shards", str(count), "--formats",
                                          args.formats], check=True, stdout=subprocess.PIPE, text=True).stdout)

    def parents_above(plan):
        sh = plan["shards"]
        return sum(math.ceil(plan["Nw"] / 2 ** l) * math.ceil(plan["Nh"] / 2 ** l)
                   for l in range(sh["block_level"] + 1, sh["lod_top_level"] + 1)) if parents else 0

    # finish's bookkeeping per tile (manifests, preview patches, scene.wrl, report.json's tile list): its CPU
    # on a 3000 x 3000 town in 144 and in 2209 tiles (vrml,obj), the difference per tile.
    small = os.path.join(args.work, "town_3000x3000_0.2")
    if not os.path.exists(os.path.join(small, "dsm.tif")):
        subprocess.run([binary, "synth", "--out", small, "--width", "3000", "--height", "3000", "--pixel-size", "0.2"],
                       check=True, stderr=subprocess.DEVNULL)
    finish_cost = {}
    for tile_size in (256, 64):
        out = folder(f"finish_{tile_size}")
        run_each([[binary, "run", "--quiet", "--dsm", os.path.join(small, "dsm.tif"), "--ortho",
                   os.path.join(small, "ortho.tif"), "--tile-size", str(tile_size), "--threads", "1",
                   "--out", out, "--shard", f"{k}/{n}"] for k in range(n)])
        _, fcpu = run_all([[binary, "finish", "--quiet", "--threads", "1", "--out", out]])
        with open(os.path.join(out, "report.json")) as f:
            finish_cost[json.load(f)["tiles"]["count"]] = fcpu
    (t1, f1), (t2, f2) = sorted(finish_cost.items())
    finish_per_tile = max(0.0, (f2 - f1) / (t2 - t1))
    finish_fixed = max(0.0, f1 - finish_per_tile * t1)
    region_tiles_side = math.ceil(math.sqrt(args.region_pixels) / 512)
    plan_dir = os.path.join(args.work, "region")
    os.makedirs(plan_dir, exist_ok=True)
    side = region_tiles_side * 512
    vrt = os.path.join(plan_dir, "region.vrt")
    with open(vrt, "w") as f:  # a raster of the region's size with no pixels: only its plan is needed
        f.write(f'<VRTDataset rasterXSize="{side}" rasterYSize="{side}"><SRS>EPSG:2154</SRS>'
                f'<GeoTransform>0, 0.5, 0, {side * 0.5}, 0, -0.5</GeoTransform>'
                '<VRTRasterBand dataType="Float32" band="1"><NoDataValue>-9999</NoDataValue></VRTRasterBand>'
                '</VRTDataset>\n')
    model = []
    for machines in (int(v) for v in args.machines.split(",")):
        plan = shard_plan(vrt, machines)
        sh = plan["shards"]
        total_tiles = plan["tiles"]
        worst = max(sh["per_shard"], key=lambda s: s["tiles"] + s["halo"])
        own_cpu = worst["tiles"] * cpu_per_tile
        if parents:  # a shard's parents inside its blocks: about a third of a parent per leaf
            own_cpu += worst["tiles"] / 3 * cpu_per_parent
        halo_cpu = worst["halo"] * cpu_per_tile * halo_share
        above = parents_above(plan)
        finish_cpu = finish_fixed + total_tiles * finish_per_tile + above * cpu_per_parent
        shard_h = [(own_cpu + (1 - r) * halo_cpu) / machine_cores / 3600 for r in (read_share, 0.0)]
        finish_h = finish_cpu / machine_cores / 3600
        one_h = total_tiles * (cpu_per_tile + (cpu_per_parent / 3 if parents else 0)) / machine_cores / 3600
        row = {"machines": machines, "region_pixels": args.region_pixels, "tiles": total_tiles,
               "block_level": sh["block_level"], "largest_shard_tiles": worst["tiles"], "its_halo": worst["halo"],
               "parents_above_blocks": above,
               "shard_hours": round(shard_h[0], 3), "shard_hours_halo_meshed": round(shard_h[1], 3),
               "finish_hours": round(finish_h, 3), "makespan_hours": round(shard_h[0] + finish_h, 3),
               "one_machine_hours": round(one_h, 1),
               "speedup": round(one_h / (shard_h[0] + finish_h), 1)}
        model.append(row)
        print(f"model: {args.region_pixels:.0e} px ({total_tiles} tiles) on {machines} two-core machines: "
              f"shards {shard_h[0]:.2f} h ({shard_h[1]:.2f} h if every halo tile is meshed), finish {finish_h:.2f} h, "
              f"makespan {row['makespan_hours']:.2f} h against {one_h:.0f} h on one machine")
    figures["model"] = {"cpu_per_tile_s": round(cpu_per_tile, 4), "cpu_per_parent_s": round(cpu_per_parent, 4),
                        "finish_cpu_per_tile_s": round(finish_per_tile, 6), "finish_cpu_fixed_s": round(finish_fixed, 3),
                        "finish_cpu_by_tiles": {str(k): round(v, 3) for k, v in finish_cost.items()},
                        "halo_read_share": round(read_share, 3), "rows": model}
    if not args.no_record:
        bench_results.append(args.json, bench_results.envelope(args.label, inputs, figures, one_report["version"], commit))


if __name__ == "__main__":
    main()
