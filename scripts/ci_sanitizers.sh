#!/usr/bin/env bash
# CI sanitizer and fuzzing jobs (called by scripts/run_tests.sh when CI is
# set or LANDMESH_SANITIZERS=1; runs alone too). Each step says what it runs
# and how long it took; the script fails on the first finding.
#   1. ASan + UBSan build (build-asan, RelWithDebInfo): the unit suite
#      without the third-party client tests (ctest -LE clients) and one
#      very slow kill-and-resume tests, and the cluster tests.
#   2. TSan build (build-tsan) against a oneTBB built with TSan from
#      Debian's source of the installed version (scripts/build_tsan_tbb.sh,
#      into build-tsan-tbb, reused when present): the pipeline and
#      end-to-end tests, which run the oneTBB flow graph with 2 threads
#      (RunEndToEnd*:SeamBoard*:Tileset*: the 3D Tiles levels too; Update*: the
#      update rounds; one globe placement: PROJ from the worker threads). With Debian's uninstrumented libtbb TSan
#      cannot see the happens-before of oneTBB's task hand-off and reports
#      races on every message passed through the graph.
#   3. libFuzzer (build-fuzz, clang 14, ASan + UBSan): tile_fuzzer for
#      ${LANDMESH_FUZZ_SECONDS:-60} s from fuzz/corpus (copied: the seeds in
#      the tree are not modified); a finding is saved in build-fuzz/findings.
# Environment: LANDMESH_SANITIZER_STEPS (default "asan tsan fuzz") picks steps.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=2
steps="${LANDMESH_SANITIZER_STEPS:-asan tsan fuzz}"

# clang 14 and its runtime (libFuzzer, sanitizers) for the fuzzer.
if [[ " $steps " == *" fuzz "* ]]; then
  missing=()
  for p in clang-14 libclang-rt-14-dev; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "ci_sanitizers: installing ${missing[*]}"
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
fi

step_start=0
begin() {
  echo "ci_sanitizers: == $1"
  step_start=$SECONDS
}
finish() { echo "ci_sanitizers: == $1 passed in $((SECONDS - step_start)) s"; }
run() {
  echo "ci_sanitizers: \$ $*"
  "$@"
}

configure() {  # build dir, then cmake options
  local dir=$1
  shift
  echo "ci_sanitizers: \$ cmake -S . -B $dir -G Ninja -DLANDMESH_BUILD_BENCH=OFF $*"
  cmake -S . -B "$dir" -G Ninja -DLANDMESH_BUILD_BENCH=OFF "$@" >/dev/null
}

if [[ " $steps " == *" asan "* ]]; then
  begin "ASan + UBSan: build-asan, ctest -LE clients"
  configure build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLANDMESH_SANITIZE=address
  run ninja -C build-asan -j "$jobs" landmesh_tests landmesh
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  # Left out (too slow under ASan, covered by the Release run of the same
  # suite): Robustness.KilledRunsResume* kills and resumes whole runs many
  # times (~520 s under ASan on 2 loaded cores, more than the rest together),
  # and so does ShardRun.AKilledShardResumes*; the cluster tests run the
  # landmesh binary under a workload manager (label cluster).
  run ctest --test-dir build-asan -LE 'clients|cluster' -E '^(Robustness\.KilledRunsResume|ShardRun\.AKilledShard)' \
    --output-on-failure -j "$jobs" --timeout 900
  unset ASAN_OPTIONS UBSAN_OPTIONS
  finish "ASan + UBSan"
fi

if [[ " $steps " == *" tsan "* ]]; then
  begin "TSan: build-tsan, landmesh_tests --gtest_filter='RunEndToEnd*:SeamBoard*:Tileset*:Update*:GlobePlacement.UtmWithEgm96Over100Km'"
  tbb_status=0
  run bash scripts/build_tsan_tbb.sh build-tsan-tbb || tbb_status=$?
  if [ "$tbb_status" -eq 77 ]; then
    echo "ci_sanitizers: == TSan SKIPPED: no TSan-instrumented oneTBB could be built here (see the line above)"
  elif [ "$tbb_status" -ne 0 ]; then
    exit "$tbb_status"
  else
    configure build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLANDMESH_SANITIZE=thread \
      -DTBB_DIR="$PWD/build-tsan-tbb/lib/cmake/TBB"
    run ninja -C build-tsan -j "$jobs" landmesh_tests landmesh
    # halt_on_error: the first race fails the test binary (exitcode 66).
    export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan.supp"
    # TSan needs a narrower mmap layout than some kernels' ASLR gives; setarch -R
    # turns address randomisation off for this process only.
    tsan_prefix=()
    if setarch "$(uname -m)" -R true 2>/dev/null; then tsan_prefix=(setarch "$(uname -m)" -R); fi
    run "${tsan_prefix[@]}" build-tsan/tests/landmesh_tests --gtest_filter='RunEndToEnd*:SeamBoard*:Tileset*:Update*:GlobePlacement.UtmWithEgm96Over100Km'
    unset TSAN_OPTIONS
    finish "TSan"
  fi
fi

if [[ " $steps " == *" fuzz "* ]]; then
  seconds="${LANDMESH_FUZZ_SECONDS:-60}"
  begin "libFuzzer: build-fuzz, tile_fuzzer -max_total_time=$seconds"
  configure build-fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLANDMESH_FUZZ=ON \
    -DLANDMESH_BUILD_TESTS=OFF
  run ninja -C build-fuzz -j "$jobs" tile_fuzzer
  work=build-fuzz/corpus
  findings=build-fuzz/findings
  rm -rf "$work" && mkdir -p "$work" "$findings"
  # Every seed must pass on its own first (a regression in a kernel shows here).
  run build-fuzz/fuzz/tile_fuzzer fuzz/corpus/*
  run build-fuzz/fuzz/tile_fuzzer -max_total_time="$seconds" -max_len=512 -timeout=30 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$findings/" "$work" fuzz/corpus
  finish "libFuzzer"
fi
echo "ci_sanitizers: all steps passed ($steps)"
