#!/usr/bin/env bash
# The glTF export in three.js (r187, headless Chromium): a seascape with a floor exported, loaded
# with GLTFLoader, played, and seen upright by a default +Y-up camera (water above, floor below),
# with no error on the page; then the same export with --compress meshopt, decoded by three.js's
# MeshoptDecoder to the plain file's vertices, triangles, keys and bones; and a close-up of the
# strawberry anemone's column, whose green spots come from the texture the export bakes.
# Usage: run.sh CLI SOURCE_DIR WORK_DIR
set -euo pipefail
cli=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
scene="$source/tests/data/render/small-reef.toml"
"$cli" export "$scene" -o "$work/small-reef.glb" --duration 2
node "$source/tools/gltf/three/three_check.mjs" "$work/small-reef.glb" "$work" --upright
"$cli" export "$scene" -o "$work/small-reef-meshopt.glb" --duration 2 --compress meshopt
node "$source/tools/gltf/three/three_check.mjs" "$work/small-reef-meshopt.glb" "$work/meshopt" \
  --upright --same-as "$work/small-reef.glb"
# The strawberry anemone's column up close: the species pattern, baked into a texture, is drawn.
node "$source/tools/gltf/three/three_check.mjs" "$work/small-reef.glb" "$work/column" \
  --camera -0.1,0.03,0.2,-0.1,0.025,0,30 --spotted-column
