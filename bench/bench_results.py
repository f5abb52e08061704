"""Results as data: the one JSON line every benchmark appends per measurement
to bench/results/<benchmark>.jsonl (format in bench/README.md).

    import bench_results
    bench_results.append("pipeline", label, inputs, figures, build_dir="build")

`inputs` says what was measured (runs with equal inputs are comparable),
`figures` what came out; both are plain JSON objects.
"""
import datetime
import json
import os
import subprocess

RESULTS_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")


def _git(src, *args):
    try:
        return subprocess.run(["git", "-C", src, *args], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def source_dir(build_dir):
    """The source tree a CMake build folder was configured from (its CMakeCache), or this checkout."""
    try:
        with open(os.path.join(build_dir, "CMakeCache.txt")) as f:
            for line in f:
                if line.startswith("CMAKE_HOME_DIRECTORY:"):
                    return line.split("=", 1)[1].strip()
    except OSError:
        pass
    return os.path.dirname(RESULTS_DIR)


def source_commit(build_dir):
    """Short commit of the build's source tree, '-dirty' when tracked files differ from it, '' outside git."""
    src = source_dir(build_dir)
    commit = _git(src, "rev-parse", "--short=7", "HEAD")
    if commit and _git(src, "status", "--porcelain", "--untracked-files=no"):
        commit += "-dirty"
    return commit


def envelope(label, inputs, figures, version, commit):
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "version": version,
        "commit": commit,
        "host_cores": os.cpu_count() or 1,
        "label": label,
        "inputs": inputs,
        "figures": figures,
    }


def append(path, line):
    """Appends one result line to `path` (a benchmark's .jsonl file)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "a") as f:
        f.write(json.dumps(line, separators=(",", ":")) + "\n")


def default_path(benchmark):
    return os.path.join(RESULTS_DIR, benchmark + ".jsonl")
