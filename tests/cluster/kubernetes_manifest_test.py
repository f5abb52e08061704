#!/usr/bin/env python3
"""The Kubernetes runbook's wiring, checked without a cluster.

Parses deploy/kubernetes/*.yaml with PyYAML (Debian's python3-yaml) and
checks what the README's "On a cluster" says: the shards are an Indexed Job
whose `completions` is the N of `--shard auto/N` (Kubernetes gives each pod
its index as JOB_COMPLETION_INDEX, which landmesh reads, so nothing may set
that variable by hand), `parallelism` is at most `completions`, every shard
resumes (`--resume`) and writes into a ReadWriteMany volume mounted at the
same path in every pod; the finish Job runs `landmesh finish --out` on that
same folder of that same volume, once; run.sh applies the shards, waits for
their Job to be complete, and only then applies finish.

    tests/cluster/kubernetes_manifest_test.py REPOSITORY

Exit 0 passed, 1 failed (each failure said), 77 PyYAML missing outside CI.
"""
import os
import re
import sys

try:
    import yaml
except ImportError:
    print("kubernetes_manifest_test: python3-yaml is missing (tests/cluster/install_cluster_tools.sh installs it)")
    sys.exit(1 if os.environ.get("CI") else 77)

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
    return condition


def option(command, name):
    """The value after `name` in a command list, or None."""
    for i, word in enumerate(command):
        if word == name and i + 1 < len(command):
            return command[i + 1]
        if word.startswith(name + "="):
            return word.split("=", 1)[1]
    return None


def mounted_path(pod, container, path):
    """The volume (by name) under which `path` lies in `container`, and its mount path."""
    best = None
    for m in container.get("volumeMounts", []):
        mp = m["mountPath"].rstrip("/")
        if path == mp or path.startswith(mp + "/"):
            if best is None or len(mp) > len(best[1]):
                best = (m["name"], mp)
    return best


def claim_of(pod, volume):
    for v in pod.get("volumes", []):
        if v["name"] == volume:
            return (v.get("persistentVolumeClaim") or {}).get("claimName")
    return None


def main():
    repo = sys.argv[1] if len(sys.argv) > 1 else "."
    folder = os.path.join(repo, "deploy", "kubernetes")
    docs = []
    for name in sorted(os.listdir(folder)):
        if name.endswith((".yaml", ".yml")):
            with open(os.path.join(folder, name)) as f:
                docs += [(name, d) for d in yaml.safe_load_all(f) if d]
    jobs = {d["metadata"]["name"]: (n, d) for n, d in docs if d.get("kind") == "Job"}
    claims = {d["metadata"]["name"]: d for _, d in docs if d.get("kind") == "PersistentVolumeClaim"}
    indexed = [(n, d) for n, d in jobs.values() if d["spec"].get("completionMode") == "Indexed"]
    if not check(len(indexed) == 1, "exactly one Indexed Job (the shards), found %d" % len(indexed)):
        return
    shards_file, shards = indexed[0]
    spec = shards["spec"]
    pod = spec["template"]["spec"]
    containers = pod["containers"]
    check(len(containers) == 1, "the shards' pod runs one container")
    shard = containers[0]
    cmd = [str(w) for w in shard.get("command", []) + shard.get("args", [])]
    check(cmd[:2] == ["landmesh", "run"], "the shards run `landmesh run`: %s" % cmd[:2])
    value = option(cmd, "--shard") or ""
    m = re.fullmatch(r"auto/(\d+)", value)
    if check(m, "the shards take their index from the Job: --shard auto/N, got %r" % value):
        n = int(m.group(1))
        check(spec.get("completions") == n, "completions (%s) is the N of --shard auto/%d" % (spec.get("completions"), n))
        check(1 <= spec.get("parallelism", 1) <= n, "parallelism (%s) within 1..%d" % (spec.get("parallelism"), n))
    for env in shard.get("env", []):
        check(env.get("name") != "JOB_COMPLETION_INDEX", "nothing sets JOB_COMPLETION_INDEX by hand (Kubernetes does)")
    check("--resume" in cmd, "a restarted shard resumes (--resume)")
    check(pod.get("restartPolicy") in ("Never", "OnFailure"), "a Job's pods restart Never or OnFailure")
    check(spec.get("backoffLimit", 6) >= n if m else True, "backoffLimit leaves every shard a retry")
    out = option(cmd, "--out")
    check(out, "the shards name --out")
    mount = mounted_path(pod, shard, out or "/")
    claim = None
    if check(mount, "--out %s lies on a mounted volume" % out):
        claim = claim_of(pod, mount[0])
        check(claim, "the shards' volume %s is a PersistentVolumeClaim" % mount[0])
        if check(claim in claims, "the claim %s is in deploy/kubernetes" % claim):
            check("ReadWriteMany" in claims[claim]["spec"].get("accessModes", []),
                  "the shared claim %s is ReadWriteMany (all shards write it at once)" % claim)
    for flag in ("--dsm", "--ortho"):
        path = option(cmd, flag)
        if path:
            check(mounted_path(pod, shard, path), "%s %s lies on a mounted volume" % (flag, path))

    finish = [(n, d) for n, d in jobs.values() if d is not shards]
    if not check(len(finish) == 1, "one finish Job beside the shards, found %d" % len(finish)):
        return
    finish_file, finish = finish[0]
    fspec = finish["spec"]
    fpod = fspec["template"]["spec"]
    fc = fpod["containers"][0]
    fcmd = [str(w) for w in fc.get("command", []) + fc.get("args", [])]
    check(fcmd[:2] == ["landmesh", "finish"], "the finish Job runs `landmesh finish`: %s" % fcmd[:2])
    check(fspec.get("completionMode", "NonIndexed") != "Indexed" and fspec.get("completions", 1) == 1
          and fspec.get("parallelism", 1) == 1, "finish runs once")
    check(option(fcmd, "--out") == out, "finish's --out (%s) is the shards' (%s)" % (option(fcmd, "--out"), out))
    fmount = mounted_path(fpod, fc, out or "/")
    if check(fmount, "finish mounts the shards' folder"):
        check(claim_of(fpod, fmount[0]) == claim and fmount[1] == mount[1],
              "finish mounts the same claim at the same path as the shards")
    check(fc.get("image") == shard.get("image"), "finish runs the shards' image")

    with open(os.path.join(folder, "run.sh")) as f:
        runbook = f.read()
    lines = [l.strip() for l in runbook.splitlines() if l.strip() and not l.strip().startswith("#")]
    def line_of(pattern):
        for i, l in enumerate(lines):
            if re.search(pattern, l):
                return i
        return None
    shards_name, finish_name = shards["metadata"]["name"], finish["metadata"]["name"]
    apply_shards = line_of(r"kubectl apply -f .*" + re.escape(shards_file))
    wait_shards = line_of(r"kubectl wait --for=condition=complete job/" + re.escape(shards_name) + r"\b")
    apply_finish = line_of(r"kubectl apply -f .*" + re.escape(finish_file))
    check(None not in (apply_shards, wait_shards, apply_finish) and apply_shards < wait_shards < apply_finish,
          "run.sh applies %s, waits for job/%s to be complete, then applies %s" % (shards_file, shards_name, finish_file))
    check(line_of(r"kubectl wait --for=condition=complete job/" + re.escape(finish_name) + r"\b") is not None,
          "run.sh waits for job/%s" % finish_name)


main()
for f in failures:
    print("kubernetes_manifest_test: FAIL:", f)
if not failures:
    print("kubernetes_manifest_test: passed")
sys.exit(1 if failures else 0)
