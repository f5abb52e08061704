#!/usr/bin/env bash
# Makes a fresh landmesh output folder for the client checks.
# Usage: make_outputs.sh [--variants TOOL] LANDMESH OUTDIR synth WIDTH HEIGHT [RUN OPTIONS...]
#        make_outputs.sh [--variants TOOL] LANDMESH OUTDIR data DSM [ORTHO|-] [RUN OPTIONS...]
# `synth` first writes a synthetic town (landmesh synth) into OUTDIR-input.
# Runs `landmesh run --formats vrml,obj,glb` into OUTDIR and `--formats
# obj,3dtiles` into OUTDIR-3dtiles (both removed first): the glb files of a
# tileset are each in their tile's frame on the globe, the others in the
# raster frame of the wrl and obj beside them.
# --variants TOOL: then TOOL OUTDIR writes OUTDIR/variants/*.glb (quantized,
# meshopt: landmesh_glb_variants).
# Exit status: landmesh's (0 done), 2 on bad usage.
set -euo pipefail
variants=""
if [ "${1:-}" = --variants ]; then variants=$2; shift 2; fi
[ $# -ge 4 ] || { echo "usage: make_outputs.sh LANDMESH OUTDIR synth W H | data DSM [ORTHO|-] [RUN OPTIONS...]" >&2; exit 2; }
bin=$1 out=$2 kind=$3
shift 3
rm -rf "$out" "$out-input" "$out-3dtiles"
mkdir -p "$(dirname "$out")"
case "$kind" in
  synth)
    w=$1 h=$2; shift 2
    "$bin" synth --out "$out-input" --width "$w" --height "$h"
    inputs=(--dsm "$out-input/dsm.tif" --ortho "$out-input/ortho.tif") ;;
  data)
    inputs=(--dsm "$1"); shift
    if [ $# -gt 0 ]; then [ "$1" != - ] && inputs+=(--ortho "$1"); shift; fi ;;
  *) echo "make_outputs: unknown kind '$kind'" >&2; exit 2 ;;
esac
t0=$(date +%s.%N)
"$bin" run --quiet "${inputs[@]}" --out "$out" --formats vrml,obj,glb "$@"
"$bin" run --quiet "${inputs[@]}" --out "$out-3dtiles" --formats obj,3dtiles "$@"
echo "make_outputs: $out ($(ls "$out/tiles" | wc -l) files in tiles/) and $out-3dtiles, $(echo "$(date +%s.%N) - $t0" | bc) s"
[ -z "$variants" ] || "$variants" "$out"
