#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, makes the
# embedded default scene (a 4096 x 4096 synthetic town at 0.2 m, about
# 0.8 x 0.8 km) and meshes it. Prints where the output is.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
scene="${SCENE_DIR:-out/town}"
result="${OUT_DIR:-out/town-mesh}"
size="${SIZE:-4096}"
if [ ! -f "$scene/dsm.tif" ]; then
  ./build/landmesh synth --out "$scene" --width "$size" --height "$size"
fi
./build/landmesh run --dsm "$scene/dsm.tif" --ortho "$scene/ortho.tif" --out "$result" --force
echo
echo "Output: $result/scene.wrl (VRML root), $result/tiles/ (OBJ/VRML/JPEG per tile), $result/preview.png, $result/report.json"
