#!/usr/bin/env python3
"""Compares two benchmark result files (JSON lines from bench/pipeline_bench.py)
and flags regressions, for nightly scripts.

    scripts/compare_bench.py BASELINE.jsonl CANDIDATE.jsonl [--time 10] [--memory 10] [--triangles 5]

Runs are matched by scene size and options; the last line of each match in a
file counts. A regression is: wall time or peak memory more than the given
percentage above the baseline, or more output triangles than the given
percentage, or a larger measured maximum error. Exit status 0 when nothing
regressed, 1 when something did (each one printed), 2 for bad usage.
"""
import argparse
import json
import sys


def load(path):
    runs = {}
    try:
        with open(path) as f:
            for n, line in enumerate(f, 1):
                line = line.strip()
                if not line:
                    continue
                try:
                    r = json.loads(line)
                except json.JSONDecodeError as e:
                    sys.exit(print(f"compare_bench: {path}:{n}: not JSON ({e})", file=sys.stderr) or 2)
                runs[(r["width"], r["height"], r.get("options", ""))] = r
    except OSError as e:
        print(f"compare_bench: {path}: {e.strerror}", file=sys.stderr)
        sys.exit(2)
    return runs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("baseline")
    ap.add_argument("candidate")
    ap.add_argument("--time", type=float, default=10.0, help="allowed wall-time increase, percent")
    ap.add_argument("--memory", type=float, default=10.0, help="allowed peak-memory increase, percent")
    ap.add_argument("--triangles", type=float, default=5.0, help="allowed output-triangle increase, percent")
    args = ap.parse_args()
    base, cand = load(args.baseline), load(args.candidate)
    regressions = 0
    for key, c in sorted(cand.items()):
        b = base.get(key)
        name = f"{key[0]}x{key[1]} {key[2]}".strip()
        if b is None:
            print(f"new    {name}: {c['wall_s']:.1f} s, {c['peak_rss_mb']:.0f} MB, {c['triangles_out']} triangles")
            continue
        checks = [("wall_s", args.time, "s"), ("peak_rss_mb", args.memory, "MB"), ("triangles_out", args.triangles, "")]
        for field, allowed, unit in checks:
            change = 100.0 * (c[field] - b[field]) / max(b[field], 1e-9)
            bad = change > allowed
            regressions += bad
            print(f"{'REGRESSION' if bad else 'ok':10} {name}: {field} {b[field]} -> {c[field]} {unit} ({change:+.1f} %)")
        if c["max_error_m"] > b["max_error_m"] + 1e-6:
            regressions += 1
            print(f"REGRESSION {name}: max_error_m {b['max_error_m']} -> {c['max_error_m']}")
    sys.exit(1 if regressions else 0)


if __name__ == "__main__":
    main()
