#!/usr/bin/env bash
# Checks that glTF files written by clipgraph read, in other tools, to the
# same world joint positions as our FK, within 1e-4 of body height:
#   - three.js' GLTFLoader (npm package `three`) under Node.js, on `.glb`
#     and `.gltf`;
#   - Blender's glTF importer (`blender` on PATH; skipped, and said so, when
#     it is not installed);
# on every BVH file of the shared mocap folder and on a replay of
# states/locomotion.ron. It also exports a glTF from each shared BVH with
# Blender's BVH importer and glTF exporter and checks that our reader gives
# that BVH's FK. Needs npm access the first time (three.js goes into
# WORKDIR/node_modules). Usage: scripts/check_gltf_readers.sh [WORKDIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
here="$root/scripts/gltf_readers"
work="${1:-$(mktemp -d)}"
mocap="${CLIPGRAPH_MOCAP_DIR:-$root/../shared/mocap}"
mkdir -p "$work/out"
cp "$here"/*.mjs "$work/"
cd "$work"
[ -d node_modules/three ] || npm install --silent --no-save three@0.170 >/dev/null
cargo build --quiet --release --no-default-features --manifest-path "$root/Cargo.toml"
bin="$root/target/release/clipgraph"
blender_bin="$(command -v blender || true)"
[ -n "$blender_bin" ] || echo "blender: NOT CHECKED: no \`blender\` on PATH (install it, e.g. apt-get install blender)"
failed=0
run() { "$@" || failed=$((failed + 1)); }

# Every reader on OUT (glb or gltf) against fk CSV times SCALE.
check_output() {
  local out="$1" csv="$2" scale="$3" label="$4"
  run node three_check.mjs "$out" "$csv" "$scale" "$label"
  if [ -n "$blender_bin" ] && [ "${out##*.}" = glb ]; then
    run "$blender_bin" -b --factory-startup --python "$here/blender_check.py" -- \
      import "$out" "$csv" "$scale" "$label" 2>/dev/null | grep -E '^blender' || failed=$((failed + 1))
  fi
}

for f in "$mocap"/*/*.bvh; do
  name=$(basename "$f" .bvh)
  scale=$("$bin" inspect "$f" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["metres_per_unit"])')
  "$bin" fk "$f" > "out/$name.csv"
  for ext in glb gltf; do
    "$bin" convert "$f" -o "out/$name.$ext"
    check_output "out/$name.$ext" "out/$name.csv" "$scale" "$name.$ext"
  done
  if [ -n "$blender_bin" ]; then
    "$blender_bin" -b --factory-startup --python "$here/blender_check.py" -- \
      export "$f" "out/$name.blender.glb" >/dev/null 2>&1
    "$bin" fk "out/$name.blender.glb" > "out/$name.blender.csv"
    run python3 "$here/compare_fk.py" "out/$name.csv" 1 "out/$name.blender.csv" "$name: Blender's BVH→glTF read by us"
  fi
done

"$bin" replay "$root/states/locomotion.ron" "$root/tests/traces/walk_run.ron" -o out/replay.bvh >/dev/null
"$bin" replay "$root/states/locomotion.ron" "$root/tests/traces/walk_run.ron" -o out/replay.glb >/dev/null
"$bin" fk out/replay.bvh > out/replay.csv
check_output out/replay.glb out/replay.csv 1 "replay locomotion.ron walk_run.ron"

if [ "$failed" -ne 0 ]; then
  echo "$failed checks failed"
  exit 1
fi
echo "all glTF checks passed"
