#!/usr/bin/env bash
# Opens a landmesh output folder with real third-party clients.
# Usage: check_outputs.sh [--no-install] [--client gltf|glb-vs-vrml|vrml|view3dscene|assimp|tileset|all]
#                         [--dsm DSM.tif] [--textured] OUTDIR
#   gltf         Khronos glTF-Validator on every tiles/*.glb and variants/*.glb,
#                and the tileset's glb files in OUTDIR-3dtiles when present
#                (meshopt ones also decoded and validated again)
#   glb-vs-vrml  each glb (glTF-Transform) agrees with its tile's wrl (three.js):
#                positions within 1 mm, v flipped, all triangles facing up
#   vrml         three.js VRMLLoader on every tiles/*.wrl and on scene.wrl
#                (its Inlines resolved, textures loaded)
#   view3dscene  Castle Game Engine's view3dscene renders scene.wrl under Xvfb
#                (Mesa llvmpipe): no warning in its log, a non-blank picture
#                (kept as OUTDIR/.landmesh/clients/view3dscene.png)
#   assimp       assimp imports every tiles/*.obj (+ .mtl) with its
#                ValidateDataStructure step: no error or warning, faces,
#                textures present
#   tileset      Chromium (SwiftShader WebGL) + three.js + 3DTilesRendererJS on
#                tileset.json and index.html of OUTDIR (or of OUTDIR-3dtiles,
#                where make_outputs.sh writes it) (tileset_check.mjs:
#                containment, textures, non-blank views, LOD switch far -> near,
#                with --dsm every tile's geographic place via gdaltransform;
#                screenshots kept in OUTDIR/.landmesh/clients/); --textured:
#                every tile textured
# The clients are installed first by install_clients.sh (fast when present)
# into $LANDMESH_CLIENTS (default /tmp/landmesh-clients); with --no-install
# (CTest, where the clients.install fixture did it) they must be there.
# Exit status: 0 all pass; 1 a client reported a problem, or the folder lacks
# the files to check; 77 the clients cannot be installed here (reason
# printed; CTest reports SKIP); 2 bad usage.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
client=all
install=(bash "$here/install_clients.sh")
if [ "${1:-}" = --no-install ]; then install+=(--check); shift; fi
if [ "${1:-}" = --client ]; then client=${2:-}; shift 2; fi
tileset_opts=()
while [ $# -gt 1 ]; do
  case "$1" in
    --dsm) tileset_opts+=(--dsm "$2"); shift 2 ;;
    --textured) tileset_opts+=(--textured); shift ;;
    *) break ;;
  esac
done
out=${1:-}
case "$client" in gltf|glb-vs-vrml|vrml|view3dscene|assimp|tileset|all) ;; *) echo "check_outputs: unknown client '$client'" >&2; exit 2;; esac
[ -n "$out" ] && [ $# -eq 1 ] || { echo "usage: check_outputs.sh [--no-install] [--client gltf|glb-vs-vrml|vrml|view3dscene|assimp|tileset|all] [--dsm DSM] [--textured] OUTDIR" >&2; exit 2; }
[ -d "$out/tiles" ] || { echo "check_outputs: $out/tiles does not exist (did the landmesh run fail?)" >&2; exit 1; }
out=$(cd "$out" && pwd)
dest="${LANDMESH_CLIENTS:-/tmp/landmesh-clients}"

"${install[@]}" "$dest"
st=$?
if [ $st -eq 77 ]; then echo "SKIP: the clients are not available here (reason above)"; exit 77; fi
[ $st -eq 0 ] || { echo "check_outputs: install_clients.sh failed (status $st)" >&2; exit 1; }
cp "$here"/*.mjs "$dest"/ || exit 1
shopt -s nullglob
rc=0
fail() { echo "  PROBLEM: $*"; rc=1; }

check_gltf() {
  # (The tileset's glb files, beside the run in OUTDIR-3dtiles, too.)
  local glbs=("$out"/tiles/*.glb "$out"-3dtiles/tiles/*.glb "$out"-3dtiles/tiles/lod*/*.glb) variants=("$out"/variants/*.glb)
  [ ${#glbs[@]} -gt 0 ] || { fail "no tiles/*.glb in $out (run with --formats ...,glb)"; return; }
  echo "== glTF-Validator: ${#glbs[@]} glb tiles, ${#variants[@]} variants"
  (cd "$dest" && node gltf_check.mjs "${glbs[@]}" "${variants[@]}") || rc=1
}

check_glb_vs_vrml() {
  local glbs=("$out"/tiles/*.glb) variants=("$out"/variants/*.glb)
  [ ${#glbs[@]} -gt 0 ] || { fail "no tiles/*.glb in $out (run with --formats ...,glb)"; return; }
  echo "== glTF-Transform vs three.js VRMLLoader: ${#glbs[@]} glb tiles, ${#variants[@]} variants"
  (cd "$dest" && node glb_vs_vrml.mjs "${glbs[@]}" "${variants[@]}") || rc=1
}

check_vrml() {
  local wrls=("$out"/tiles/*.wrl)
  [ ${#wrls[@]} -gt 0 ] && [ -f "$out/scene.wrl" ] || { fail "no scene.wrl or tiles/*.wrl in $out"; return; }
  echo "== three.js VRMLLoader: scene.wrl + ${#wrls[@]} tiles"
  (cd "$dest" && node vrml_check.mjs "$out/scene.wrl" "${wrls[@]}") || rc=1
}

check_view3dscene() {
  [ -f "$out/scene.wrl" ] || { fail "no scene.wrl in $out"; return; }
  local tmp shot log colours st problems=()
  tmp=$(mktemp -d)
  mkdir -p "$out/.landmesh/clients"
  shot="$out/.landmesh/clients/view3dscene.png"
  rm -f "$shot"
  echo "== view3dscene: $out/scene.wrl"
  # A fresh HOME gives a fresh config and log file. view3dscene exits 0 whatever it finds: read its log.
  HOME=$tmp timeout 180 xvfb-run -a -s "-screen 0 1280x1024x24" \
    view3dscene "$out/scene.wrl" --geometry 800x600 --screenshot 0 "$shot" >"$tmp/stdout" 2>&1
  st=$?
  log=$tmp/.config/view3dscene/view3dscene.log
  [ $st -eq 0 ] || problems+=("view3dscene exit status $st: $(tail -3 "$tmp/stdout" | tr '\n' ' ')")
  if [ -s "$shot" ]; then
    colours=$(/usr/bin/convert "$shot" -format '%k' info: 2>/dev/null || echo 0)
    [ "$colours" -ge 64 ] || problems+=("screenshot looks blank ($colours colours)")
  else
    problems+=("no screenshot written"); colours=0
  fi
  if [ -f "$log" ]; then
    # A warning can span two lines ("Warning: Texture: Cannot load the texture:\nUnable to open file ...").
    # (Each warning is kept; a plain `getline` would swallow a warning that follows another.)
    while IFS= read -r l; do problems+=("log: $l"); done < <(awk '
        /^Warning:/ { if (w != "") print w; w = $0; cont = 1; next }
        cont && w != "" && $0 !~ /^(Warning:|Config:|Path:|Rendering|Loaded|Textures:|-----|  [0-9])/ { w = w " " $0 }
        { cont = 0 }
        END { if (w != "") print w }' "$log" |
      grep -vE 'OpenAL|Sound:|ApplicationConfig')
    echo "  $(grep -m1 '^Loaded "' "$log")"
    echo "  $(grep -m1 '^Rendering Initialized' "$log")"
  else
    problems+=("no log file ($log)")
  fi
  echo "  screenshot $shot: ${colours} colours"
  for p in "${problems[@]}"; do fail "$p"; done
  [ ${#problems[@]} -eq 0 ] && echo "  OK"
  rm -rf "$tmp"
}

check_assimp() {
  local objs=("$out"/tiles/*.obj) f tmp log info faces verts texs bad=0
  [ ${#objs[@]} -gt 0 ] || { fail "no tiles/*.obj in $out"; return; }
  echo "== assimp: ${#objs[@]} obj files"
  for f in "${objs[@]}"; do
    tmp=$(mktemp -d)
    local problems=()
    # -vds: run ValidateDataStructure; -l: print the import log. Progress lines ("12.5 %") dropped.
    log=$(cd "$(dirname "$f")" && assimp dump "$f" "$tmp/out.assxml" -l -vds 2>&1 | grep -vE '^ *[0-9.]+ %$')
    info=$(cd "$(dirname "$f")" && assimp info "$f" 2>&1 | grep -vE '^ *[0-9.]+ %$')
    faces=$(sed -n 's/^Faces: *//p' <<<"$info"); verts=$(sed -n 's/^Vertices: *//p' <<<"$info")
    if grep -q 'ERROR' <<<"$info" || [ ! -s "$tmp/out.assxml" ]; then problems+=("import failed: $(grep -m1 -i 'error' <<<"$info$log")"); fi
    while IFS= read -r l; do [ -n "$l" ] && problems+=("log: $l"); done < <(grep -E '^(Error|Warn)' <<<"$log")
    [ "${faces:-0}" -gt 0 ] 2>/dev/null || problems+=("no faces")
    texs=$(awk '/^Texture Refs:/{on=1;next} on&&/^ +'"'"'/{gsub(/^ +'"'"'|'"'"'$/,"");print;next} on{on=0}' <<<"$info")
    while IFS= read -r t; do
      [ -z "$t" ] && continue
      [ -f "$(dirname "$f")/$t" ] || problems+=("texture missing: $t")
    done < <(sort -u <<<"$texs")
    if [ ${#problems[@]} -gt 0 ]; then
      bad=$((bad + 1)); echo "$f: FAIL verts=${verts:-?} faces=${faces:-?}"
      for p in "${problems[@]}"; do fail "$p"; done
    else
      echo "$f: OK verts=${verts:-?} faces=${faces:-?} textures=$(sort -u <<<"$texs" | grep -c .)"
    fi
    rm -rf "$tmp"
  done
  echo "  assimp: $((${#objs[@]} - bad)) of ${#objs[@]} obj files OK"
}

check_tileset() {
  local dir=$out
  [ -f "$dir/tileset.json" ] || [ ! -f "$out-3dtiles/tileset.json" ] || dir=$out-3dtiles
  [ -f "$dir/tileset.json" ] || { fail "no tileset.json in $out (run with --formats ...,3dtiles)"; return; }
  echo "== Chromium + three.js + 3DTilesRendererJS: $dir/tileset.json, index.html"
  (cd "$dest" && timeout 400 node tileset_check.mjs "${tileset_opts[@]}" "$dir") || rc=1
}

case "$client" in
  gltf) check_gltf ;;
  glb-vs-vrml) check_glb_vs_vrml ;;
  vrml) check_vrml ;;
  view3dscene) check_view3dscene ;;
  assimp) check_assimp ;;
  tileset) check_tileset ;;
  all) check_gltf; check_glb_vs_vrml; check_vrml; check_view3dscene; check_assimp; check_tileset ;;
esac
[ $rc -eq 0 ] && echo "check_outputs: $client: PASS ($out)" || echo "check_outputs: $client: FAIL ($out)"
exit $rc
