#!/usr/bin/env bash
# Installs what the `cluster` tests need from Debian when it is missing:
# slurm-wlm and munge (a real single-node Slurm cluster,
# slurm_array_test.sh) and python3-yaml (kubernetes_manifest_test.py parses
# deploy/kubernetes/ with PyYAML). Needs root or password-less sudo, and apt
# access, only when a package is missing. The packages' services are not
# used (the test starts its own daemons on their own ports); on a machine
# with systemd Debian enables them at install (apt-get purge removes them).
#
# Exit status: 0 ready; 77 cannot install here (not root, no sudo; the
# tests then skip) unless CI is set, where that is a failure (1); 1 apt failed.
set -uo pipefail
packages=(slurm-wlm munge python3-yaml)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_cluster_tools: ${packages[*]} present"
  exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  if sudo -n true 2>/dev/null; then
    sudo="sudo -n"
  else
    echo "install_cluster_tools: ${missing[*]} missing, and neither root nor password-less sudo to install them"
    [ -n "${CI:-}" ] && exit 1
    exit 77
  fi
fi
echo "install_cluster_tools: installing ${missing[*]}"
limit="${LANDMESH_CLUSTER_TOOLS_TIMEOUT:-600}"
log=$(mktemp)
if ! { timeout "$limit" $sudo apt-get update -qq &&
  DEBIAN_FRONTEND=noninteractive timeout "$limit" $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
  echo "install_cluster_tools: apt-get failed:" >&2
  tail -n 20 "$log" >&2
  rm -f "$log"
  exit 1
fi
rm -f "$log"
echo "install_cluster_tools: done"
