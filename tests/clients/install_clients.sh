#!/usr/bin/env bash
# Installs the third-party clients the `clients` tests open landmesh's outputs
# with: Debian packages (view3dscene, Xvfb, assimp, ImageMagick, Chromium +
# a font for the browser check, gdal-bin for gdaltransform) and npm packages
# (Khronos glTF-Validator, three.js, glTF-Transform + meshoptimizer to decode
# EXT_meshopt_compression, 3DTilesRendererJS, playwright-core to drive the
# Debian Chromium) into DEST.
#
# Usage: install_clients.sh [--check] [DEST]   (DEST default: $LANDMESH_CLIENTS
#                                               or /tmp/landmesh-clients)
# --check: install nothing, only say whether the clients are ready (0) or
# not (77, with the reason of the last failed install).
# Idempotent: when everything is there it returns in well under a second.
# Time bounded: apt-get and npm each get LANDMESH_CLIENTS_TIMEOUT seconds
# (default 420). Needs root (or password-less sudo) only when a Debian
# package is missing, and the npm registry only when an npm package is.
# No browser is downloaded (playwright-core drives /usr/bin/chromium).
#
# Exit status: 0 ready; 77 the clients cannot be installed here (the reason
# is printed and kept in DEST/unavailable.txt, tests then report SKIP);
# 1 something else went wrong (the failing command and its log tail are printed).
set -uo pipefail
check_only=0
if [ "${1:-}" = --check ]; then check_only=1; shift; fi
dest="${1:-${LANDMESH_CLIENTS:-/tmp/landmesh-clients}}"
limit="${LANDMESH_CLIENTS_TIMEOUT:-420}"
apt_packages=(xvfb xauth view3dscene assimp-utils imagemagick chromium fonts-dejavu-core gdal-bin)
# Pinned so that a check means the same thing tomorrow.
npm_packages=(gltf-validator@2.0.0-dev.3.10 three@0.187.0 @gltf-transform/core@4.5.1
  @gltf-transform/extensions@4.5.1 meshoptimizer@1.3.0 3d-tiles-renderer@0.5.3 playwright-core@1.65.2)
stamp_text="${apt_packages[*]} | ${npm_packages[*]}"

mkdir -p "$dest" || { echo "install_clients: cannot create $dest" >&2; exit 77; }
unavailable() {
  echo "install_clients: clients unavailable: $*" | tee "$dest/unavailable.txt" >&2
  exit 77
}

missing_apt() {
  local p
  for p in "${apt_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}

# Fast path: same package list already installed.
if [ -f "$dest/installed.txt" ] && [ "$(cat "$dest/installed.txt")" = "$stamp_text" ] &&
   [ -z "$(missing_apt)" ] && [ -d "$dest/node_modules/gltf-validator" ] && [ -d "$dest/node_modules/3d-tiles-renderer" ]; then
  rm -f "$dest/unavailable.txt"
  exit 0
fi
if [ $check_only = 1 ]; then
  echo "install_clients: clients unavailable: $(cat "$dest/unavailable.txt" 2>/dev/null | sed 's/^install_clients: clients unavailable: //' ||
    echo "not installed in $dest (run tests/clients/install_clients.sh)")" >&2
  exit 77
fi

# One installer at a time (CTest may start several client tests at once).
exec 9>"$dest/.lock"
flock -w "$((limit * 2))" 9 || unavailable "another install has held $dest/.lock for over $((limit * 2)) s"

command -v dpkg-query >/dev/null || unavailable "not a Debian system (no dpkg-query); install ${apt_packages[*]} by hand"
mapfile -t missing < <(missing_apt)
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    if sudo -n true 2>/dev/null; then sudo="sudo -n"
    else unavailable "Debian packages missing (${missing[*]}) and no root or password-less sudo to install them"; fi
  fi
  echo "install_clients: apt-get install ${missing[*]} (at most ${limit} s)"
  log="$dest/apt.log"
  if ! timeout "$limit" $sudo apt-get update -qq >"$log" 2>&1; then
    unavailable "apt-get update failed or took over ${limit} s (no Debian mirror reachable?): $(tail -2 "$log" | tr '\n' ' ')"
  fi
  if ! DEBIAN_FRONTEND=noninteractive timeout "$limit" $sudo apt-get install -y -qq --no-install-recommends \
       "${missing[@]}" >>"$log" 2>&1; then
    unavailable "apt-get install ${missing[*]} failed or took over ${limit} s: $(tail -3 "$log" | tr '\n' ' ')"
  fi
fi

command -v node >/dev/null && command -v npm >/dev/null || unavailable "node and npm are needed (apt-get install nodejs npm)"
node_major=$(node -p 'process.versions.node.split(".")[0]')
[ "$node_major" -ge 18 ] || unavailable "node >= 18 needed, found $(node --version)"
cd "$dest" || exit 1
[ -f package.json ] || echo '{"name":"landmesh-clients","private":true,"type":"module"}' >package.json
echo "install_clients: npm install ${npm_packages[*]} into $dest (at most ${limit} s)"
if ! PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 PUPPETEER_SKIP_DOWNLOAD=1 timeout "$limit" \
     npm install --no-audit --no-fund --no-progress --loglevel=error "${npm_packages[@]}" >"$dest/npm.log" 2>&1; then
  unavailable "npm install failed or took over ${limit} s (registry $(npm config get registry) unreachable?): $(tail -3 "$dest/npm.log" | tr '\n' ' ')"
fi
echo "$stamp_text" >"$dest/installed.txt"
rm -f "$dest/unavailable.txt"
echo "install_clients: clients ready in $dest"
