#!/bin/sh
# Regenerates the procedural clips in assets/ bit for bit, and their
# stick-figure strips in docs/:
#   sh assets/regenerate.sh
# The test `committed_assets_equal_a_fresh_run` (tests/synth.rs) checks that
# the committed BVH files equal what this produces.
set -e
cd "$(dirname "$0")/.."
synth() { cargo run --quiet --release -- synth "$@"; }
# wave: the right hand waving over a standing body, for the wave layer of
# states/locomotion_wave.ron.
for gait in idle walk run wave; do
    synth --gait "$gait" -o "assets/$gait.bvh" --preview "docs/$gait.png"
done
# Walking round a circle of 1.9 m radius, in 8 cycles: loops in place.
synth --gait walk --turn 360 --cycles 8 -o assets/walk_turn_left.bvh --preview docs/walk_turn_left.png
# The right curve: states/locomotion.ron plays the left one mirrored instead
# (mirror_of), but synth's own stays as a fixture of its turn direction
# (tests/synth.rs), the glTF and bake tests and the fuzz seeds.
synth --gait walk --turn -360 --cycles 8 -o assets/walk_turn_right.bvh
# The speed blend space's slower walk and jog (states/locomotion_blend.ron).
synth --gait walk --speed 0.8 -o assets/walk_slow.bvh
synth --gait run --speed 2.6 -o assets/jog.bvh
# A walk curving left by 30 degrees a cycle (two cycles), for the 2D blend
# space of tests/states/blend_2d.ron; its right turn is its mirror.
synth --gait walk --turn 60 --cycles 2 -o assets/walk_curve_left.bvh
