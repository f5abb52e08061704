#!/usr/bin/env bash
# The README's second command, and what CI runs (.ci/run): installs what is
# missing, builds, and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j 2 --timeout 900
if [ -n "${CI:-}" ] || [ "${LANDMESH_SANITIZERS:-0}" = 1 ]; then bash scripts/ci_sanitizers.sh; fi
