#!/usr/bin/env bash
# Installs what landmesh needs on Debian 12 (as root, or with sudo), and
# nothing when everything is already there.
set -euo pipefail
packages=(build-essential cmake ninja-build ccache pkg-config
  libgdal-dev libtbb-dev libturbojpeg0-dev libzstd-dev zlib1g-dev libgtest-dev
  libcli11-dev nlohmann-json3-dev libmeshoptimizer-dev libproj-dev proj-data)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install_deps: done"
