#!/bin/sh
# Renders the simplifier's result on one 512 x 512 tile of the synthetic
# (one image pixel per grid pixel, about 170 KB)
# town (0.2 m, default max error) as a red wireframe over a hillshade:
# roof outlines keep their edges, flat ground becomes large triangles.
# Usage: scripts/render_simplify_wireframe.sh BUILD_DIR OUT.png [MAX_ERROR]
# Needs the simplify_bench program (built with the benchmarks) and GDAL's
# gdal_translate (PNM -> PNG).
set -eu
build=${1:?usage: $0 BUILD_DIR OUT.png [MAX_ERROR]}
out=${2:?usage: $0 BUILD_DIR OUT.png [MAX_ERROR]}
maxerr=${3:-0.5}
ppm=$(mktemp --suffix=.ppm)
trap 'rm -f "$ppm" "$ppm.aux.xml"' EXIT
"$build/bench/simplify_bench" --no-record --repeat 1 --max-error "$maxerr" --wireframe "$ppm" --wireframe-scale 1 > /dev/null
gdal_translate -q -of PNG -co ZLEVEL=9 "$ppm" "$out"
echo "wrote $out"
