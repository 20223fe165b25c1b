#!/usr/bin/env bash
# Checks that BVH files written by `clipgraph convert` load in other tools and
# mean the same rotations there as the source files do:
#   - three.js' BVHLoader (npm package `three`), run under Node.js;
#   - the Python `bvh` package (PyPI), with rotations rebuilt by numpy.
# Then it runs scripts/check_gltf_readers.sh for the glTF output.
# For every file in the shared mocap folder, it rewrites the file (as is, and
# with --order ZXY), reads source and output with each tool, and compares
# every joint's rotation in every frame. Needs network access to npm and PyPI
# the first time. Usage: scripts/check_external_readers.sh [WORKDIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="${1:-$(mktemp -d)}"
mocap="${CLIPGRAPH_MOCAP_DIR:-$root/../shared/mocap}"
mkdir -p "$work/out"
cd "$work"
[ -d node_modules/three ] || npm install --silent three@0.170 >/dev/null
python3 -c "import bvh, numpy" 2>/dev/null || pip install -q bvh numpy
cargo build --quiet --release --manifest-path "$root/Cargo.toml"
bin="$root/target/release/clipgraph"
pairs=()
for f in "$mocap"/*/*.bvh; do
  name=$(basename "$f" .bvh)
  "$bin" convert "$f" -o "out/$name.bvh"
  "$bin" convert "$f" -o "out/$name.zxy.bvh" --order ZXY
  pairs+=("$f" "out/$name.bvh" "$f" "out/$name.zxy.bvh")
done

cat > three_check.mjs <<'JS'
import { readFileSync } from 'node:fs';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
const [source, written] = process.argv.slice(2);
const load = (p) => new BVHLoader().parse(readFileSync(p, 'utf8'));
const a = load(source), b = load(written);
if (a.skeleton.bones.length !== b.skeleton.bones.length) throw new Error('bone count differs');
let worst = 0;
for (const ta of a.clip.tracks.filter((t) => t.name.endsWith('.quaternion'))) {
  const tb = b.clip.tracks.find((t) => t.name === ta.name);
  if (!tb || tb.times.length !== ta.times.length) throw new Error(`track ${ta.name} differs`);
  for (let k = 0; k < ta.values.length; k += 4) {
    // Angle between the rotations from the chord |qa ∓ qb| (acos of a
    // float32 dot product is too coarse near 1).
    let plus = 0, minus = 0;
    for (let c = 0; c < 4; c++) {
      plus += (ta.values[k + c] + tb.values[k + c]) ** 2;
      minus += (ta.values[k + c] - tb.values[k + c]) ** 2;
    }
    worst = Math.max(worst, 4 * Math.asin(Math.min(1, Math.sqrt(Math.min(plus, minus)) / 2)));
  }
}
if (worst > 1e-4) throw new Error(`rotation differs by ${worst} rad`);
console.log(`three.js  ok  ${written}  bones=${b.skeleton.bones.length} frames=${b.clip.tracks[0].times.length} worst=${worst.toExponential(2)} rad`);
JS

cat > python_check.py <<'PY'
import sys, numpy as np
from bvh import Bvh
def rotations(path):
    with open(path) as f:
        m = Bvh(f.read())
    out = {}
    for j in m.get_joints_names():
        chans = [c for c in m.joint_channels(j) if c.endswith('rotation')]
        vals = np.array(m.frames_joint_channels(j, chans), dtype=float)
        mats = np.tile(np.eye(3), (len(vals), 1, 1))
        for k, c in enumerate(chans):
            a = np.radians(vals[:, k]); cs, sn = np.cos(a), np.sin(a)
            r = np.tile(np.eye(3), (len(vals), 1, 1))
            i, l = {'X': (1, 2), 'Y': (2, 0), 'Z': (0, 1)}[c[0]]
            r[:, i, i] = cs; r[:, l, l] = cs; r[:, i, l] = -sn; r[:, l, i] = sn
            mats = mats @ r
        out[j] = mats
    return m.nframes, len(m.frames), m.frame_time, out
na, rows_a, fa, ra = rotations(sys.argv[1]); nb, rows_b, fb, rb = rotations(sys.argv[2])
assert rows_b == nb, f"the package read {rows_b} of {nb} frames of our file"
assert na == nb and abs(fa - fb) < 1e-12 and ra.keys() == rb.keys()
if rows_a < na:  # the package itself drops rows of some source files
    print(f"note: the package reads only {rows_a} of {na} frames of the source")
n = min(rows_a, rows_b)
worst = max(np.abs(ra[j][:n] - rb[j][:n]).max() for j in ra)
assert worst < 1e-4, worst
print(f"python bvh ok  {sys.argv[2]}  joints={len(rb)} frames={nb} worst matrix entry diff={worst:.1e}")
PY

for ((k = 0; k < ${#pairs[@]}; k += 2)); do
  node three_check.mjs "${pairs[k]}" "${pairs[k+1]}"
  python3 python_check.py "${pairs[k]}" "${pairs[k+1]}"
done
echo "all ${#pairs[@]} files checked"

# glTF output: three.js, Blender, and our reader on Blender's export.
"$root/scripts/check_gltf_readers.sh" "$work/gltf"
