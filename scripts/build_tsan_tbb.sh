#!/usr/bin/env bash
# Builds oneTBB with ThreadSanitizer into PREFIX, from Debian's own source
# package of the installed libtbb-dev version (fetched from the machine's
# Debian mirror through a private deb-src list: the system's apt
# configuration is not touched). ThreadSanitizer only sees the
# happens-before of oneTBB's task hand-offs when the library itself is
# instrumented; Debian's binary package is not. Used by the TSan step of
# scripts/ci_sanitizers.sh; takes a few minutes on 2 cores, once (the
# prefix is reused when it already holds the library).
# Usage: scripts/build_tsan_tbb.sh PREFIX   (LANDMESH_DEBIAN_MIRROR overrides the mirror)
# Exit status 77 (and a line saying why) when the source cannot be fetched
# (no Debian mirror reachable): the caller reports the TSan step skipped.
set -euo pipefail
prefix=$(realpath -m "${1:?usage: $0 PREFIX}")
if [ -f "$prefix/lib/cmake/TBB/TBBConfig.cmake" ]; then
  echo "build_tsan_tbb: $prefix already holds a TSan oneTBB"
  exit 0
fi
version=$(dpkg-query -W -f='${source:Version}' libtbb-dev)
codename=$(. /etc/os-release && echo "${VERSION_CODENAME:-bookworm}")
mirror=$(grep -hoE '^URIs: *http[^ ]*debian/?$' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -1 | sed 's/^URIs: *//')
mirror=${LANDMESH_DEBIAN_MIRROR:-${mirror:-http://deb.debian.org/debian}}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/lists/partial"
cat > "$work/src.sources" <<EOF
Types: deb-src
URIs: $mirror
Suites: $codename $codename-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
apt_opts=(-o "Dir::Etc::SourceParts=$work" -o Dir::Etc::SourceList=/dev/null -o "Dir::State::Lists=$work/lists"
          -o APT::Sandbox::User=root)
echo "build_tsan_tbb: fetching Debian's onetbb $version source from $mirror ($codename)"
if ! apt-get "${apt_opts[@]}" -qq update ||
   ! (cd "$work" && apt-get "${apt_opts[@]}" -qq source --download-only "onetbb=$version" >/dev/null); then
  echo "build_tsan_tbb: cannot fetch the onetbb $version source package from $mirror" >&2
  exit 77
fi
tarball=$(find "$work" -maxdepth 1 -name 'onetbb_*.orig.tar.*' | head -1)
[ -n "$tarball" ] || { echo "build_tsan_tbb: no onetbb source tarball was downloaded" >&2; exit 77; }
tar -C "$work" -xf "$tarball"
srcdir=$(find "$work" -maxdepth 1 -type d -name 'oneTBB-*' | head -1)
echo "build_tsan_tbb: building $(basename "$srcdir") with -fsanitize=thread into $prefix"
cmake -S "$srcdir" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTBB_SANITIZE=thread \
  -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF -DCMAKE_INSTALL_PREFIX="$prefix" >/dev/null
ninja -C "$work/build" -j 2 install >/dev/null
echo "build_tsan_tbb: done"
