"""Blender's side of the glTF checks; run as
`blender -b --factory-startup --python blender_check.py -- MODE ARGS`.

import FILE.glb FK.csv SCALE LABEL: imports our file with Blender's glTF
importer and compares every joint's world position (pose bone heads) at
every key time with `clipgraph fk` CSV times SCALE.

export SOURCE.bvh OUT.glb: imports a BVH with Blender's BVH importer and
exports it with Blender's glTF exporter, for our reader to read back.
"""
import json
import statistics
import struct
import sys

import bpy


def read_reference(csv, scale):
    frames = {}
    with open(csv) as f:
        next(f)
        for line in f:
            frame, name, x, y, z = line.strip().split(",")
            frames.setdefault(int(frame), {})[name] = (float(x) * scale, float(y) * scale, float(z) * scale)
    return frames


def glb_json(path):
    with open(path, "rb") as f:
        data = f.read()
    length = struct.unpack_from("<I", data, 12)[0]
    return json.loads(data[20:20 + length])


def key_times(doc):
    accessor = doc["animations"][0]["samplers"][0]["input"]
    return doc["accessors"][accessor]["count"], doc["accessors"][accessor]["max"][0]


def check_import(path, csv, scale, label):
    reference = read_reference(csv, float(scale))
    doc = glb_json(path)
    count, last = key_times(doc)
    dt = last / (count - 1)
    scene = bpy.context.scene
    scene.render.fps = max(1, round(1 / dt))
    scene.render.fps_base = 1.0
    bpy.ops.import_scene.gltf(filepath=path)
    arm = next(o for o in scene.objects if o.type == "ARMATURE")
    fps = scene.render.fps
    worst = 0.0
    for k in range(count):
        frame = k * dt * fps
        scene.frame_set(int(frame), subframe=frame - int(frame))
        for name, r in reference[k].items():
            bone = arm.pose.bones.get(name)
            if bone is None:
                raise SystemExit(f"bone {name} missing")
            b = arm.matrix_world @ bone.head
            # Blender is Z-up: glTF (x, y, z) is Blender (x, -z, y).
            p = (b.x, b.z, -b.y)
            worst = max(worst, sum((p[i] - r[i]) ** 2 for i in range(3)) ** 0.5)
    heights = []
    for joints in reference.values():
        ys = [p[1] for p in joints.values()]
        heights.append(max(ys) - min(ys))
    height = statistics.median(heights)
    relative = worst / height
    status = "ok  " if relative <= 1e-4 else "FAIL"
    print(f"blender   {status}  {label}  joints={len(reference[0])} frames={count} max error {worst:.2e} m = {relative:.2e} of body height ({height:.3f} m)")
    if relative > 1e-4:
        raise SystemExit(1)


def allow_old_open_modes():
    """Blender 3.4's BVH importer opens files with mode 'rU', which Python
    3.11 (Debian's Blender runs on the system Python) no longer accepts:
    give the importer an `open` that drops the 'U'."""
    import builtins

    from io_anim_bvh import import_bvh

    import_bvh.open = lambda path, mode="r", *a, **k: builtins.open(path, mode.replace("U", ""), *a, **k)


def export(bvh, out):
    allow_old_open_modes()
    bpy.ops.import_anim.bvh(filepath=bvh, update_scene_fps=True, update_scene_duration=True)
    bpy.ops.export_scene.gltf(filepath=out, export_format="GLB", export_animations=True)


args = sys.argv[sys.argv.index("--") + 1:]
if args[0] == "import":
    check_import(*args[1:])
elif args[0] == "export":
    export(*args[1:])
else:
    raise SystemExit(f"unknown mode {args[0]}")
