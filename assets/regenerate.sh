#!/bin/sh
# Regenerates the procedural clips in assets/ bit for bit, and their
# stick-figure strips in docs/:
#   sh assets/regenerate.sh
# The test `committed_assets_equal_a_fresh_run` (tests/synth.rs) checks that
# the committed BVH files equal what this produces.
set -e
cd "$(dirname "$0")/.."
for gait in idle walk run; do
    cargo run --quiet --release -- synth --gait "$gait" -o "assets/$gait.bvh" --preview "docs/$gait.png"
done
