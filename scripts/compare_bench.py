#!/usr/bin/env python3
"""Compares two sets of benchmark results in one results file
(bench/results/<benchmark>.jsonl, format in bench/README.md) and flags
regressions, for nightly scripts.

    scripts/compare_bench.py RESULTS.jsonl BASE CANDIDATE
                             [--time 10] [--memory 10] [--triangles 5] [--rmse 5]

BASE and CANDIDATE each select lines by label, by commit (a prefix of at least
4 characters) or by both (LABEL@COMMIT). A selection must name one commit. Lines
are matched by their `inputs`; where a selection holds several lines with the
same inputs (repeated or interleaved runs), each figure is their median.
A regression is: a time (wall_s, seconds, cpu_seconds) or peak memory more than
the given percentage above the base, more output triangles than the given
percentage, a larger maximum error (by more than 1e-6) or an RMSE more than
the given percentage above, or more of a defect count (cracks, flipped, ...).
Exit status 0 when nothing regressed, 1 when something did (each printed),
2 for bad usage (a file that cannot be read, a selection that matches nothing
or several commits).
"""
import argparse
import json
import statistics
import sys

# figure name (dotted for nested objects) -> kind of check
RULES = {
    "wall_s": "time", "seconds": "time", "cpu_seconds": "time",
    "peak_rss_mb": "memory",
    "triangles_out": "triangles",
    "max_error_m": "max_error", "max_error": "max_error",
    "rmse_m": "rmse", "rmse": "rmse",
    "flipped": "defects",
}
DEFECTS = ("cracks", "t_junctions", "non_manifold_edges", "flipped", "degenerate", "uncovered", "covered_twice")


def fail(message):
    print(f"compare_bench: {message}", file=sys.stderr)
    sys.exit(2)


def load(path):
    lines = []
    try:
        with open(path) as f:
            for n, text in enumerate(f, 1):
                text = text.strip()
                if not text:
                    continue
                try:
                    line = json.loads(text)
                except json.JSONDecodeError as e:
                    fail(f"{path}:{n}: not JSON ({e})")
                if not isinstance(line, dict) or not isinstance(line.get("inputs"), dict) or \
                        not isinstance(line.get("figures"), dict):
                    fail(f"{path}:{n}: not a result line (needs 'inputs' and 'figures' objects)")
                lines.append(line)
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    return lines


def matches(line, selector):
    label, _, commit = selector.partition("@")
    commit_of = str(line.get("commit", ""))
    if commit:
        return line.get("label") == label and commit_of.startswith(commit)
    if line.get("label") == selector:
        return True
    return len(selector) >= 4 and commit_of.startswith(selector)


def select(lines, selector, path):
    chosen = [line for line in lines if matches(line, selector)]
    if not chosen:
        fail(f"{path}: no line matches '{selector}' (a label, a commit, or LABEL@COMMIT)")
    commits = sorted({str(line.get("commit", "")) for line in chosen})
    if len(commits) > 1:
        fail(f"{path}: '{selector}' matches {len(commits)} commits ({', '.join(commits)}); "
             f"say which with {selector.partition('@')[0]}@COMMIT")
    return chosen


def flatten(figures, prefix=""):
    out = {}
    for key, value in figures.items():
        name = prefix + key
        if isinstance(value, dict):
            out.update(flatten(value, name + "."))
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            out[name] = value
    return out


def kind_of(name):
    last = name.rsplit(".", 1)[-1]
    if name.startswith("check.") and last in DEFECTS:
        return "defects"
    if "." in name:
        return None  # per-stage and other nested figures are not judged
    return RULES.get(name)


def grouped(lines):
    """inputs (canonical text) -> {figure: median over the lines}"""
    groups = {}
    for line in lines:
        key = json.dumps(line["inputs"], sort_keys=True)
        groups.setdefault(key, []).append(flatten(line["figures"]))
    return {key: {name: statistics.median(f[name] for f in runs if name in f)
                  for name in sorted({n for f in runs for n in f})} | {"_runs": len(runs)}
            for key, runs in groups.items()}


def fmt(v):
    return f"{v:.0f}" if abs(v) >= 1e5 else f"{v:.6g}"


def describe(key):
    inputs = json.loads(key)
    return " ".join(f"{k}={v}" for k, v in inputs.items() if v not in ("", None))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", help="a results file, e.g. bench/results/pipeline.jsonl")
    ap.add_argument("base", help="label, commit or LABEL@COMMIT of the baseline lines")
    ap.add_argument("candidate", help="label, commit or LABEL@COMMIT of the lines to judge")
    ap.add_argument("--time", type=float, default=10.0, help="allowed time increase, percent")
    ap.add_argument("--memory", type=float, default=10.0, help="allowed peak-memory increase, percent")
    ap.add_argument("--triangles", type=float, default=5.0, help="allowed output-triangle increase, percent")
    ap.add_argument("--rmse", type=float, default=5.0, help="allowed RMSE increase, percent")
    args = ap.parse_args()
    lines = load(args.results)
    base = grouped(select(lines, args.base, args.results))
    cand = grouped(select(lines, args.candidate, args.results))
    allowed = {"time": args.time, "memory": args.memory, "triangles": args.triangles, "rmse": args.rmse}
    regressions = 0
    for key in sorted(cand):
        c, b, name = cand[key], base.get(key), describe(key)
        if b is None:
            print(f"{'new':10} {name}")
            continue
        runs = f"(median of {b['_runs']} / {c['_runs']} runs)" if b["_runs"] > 1 or c["_runs"] > 1 else ""
        for figure in sorted(c):
            kind = kind_of(figure)
            if kind is None or figure not in b:
                continue
            old, new = b[figure], c[figure]
            if kind == "max_error":
                bad, change = new > old + 1e-6, f"{new - old:+.4g}"
            elif kind == "defects":
                bad, change = new > old, f"{new - old:+g}"
            else:
                pct = 100.0 * (new - old) / max(abs(old), 1e-9)
                bad, change = pct > allowed[kind], f"{pct:+.1f} %"
            regressions += bad
            print(f"{'REGRESSION' if bad else 'ok':10} {name}: {figure} {fmt(old)} -> {fmt(new)} ({change}) {runs}".rstrip())
    for key in sorted(set(base) - set(cand)):
        print(f"{'gone':10} {describe(key)}")
    sys.exit(1 if regressions else 0)


if __name__ == "__main__":
    main()
