"""Checks a reebrig GLB in headless Blender (Debian's blender package).

Usage:
    blender -b --factory-startup --python-exit-code 1 \
        --python scripts/blender_check.py -- FILE.glb [FILE.glb ...]

For each file: imports it with Blender's glTF importer; checks there is one
armature with one bone per skin joint (same names) and a mesh with a vertex
group per bone; rotates one bone (a non-root bone with a child, bound 100 %
to some vertices) 45 degrees in pose mode and checks that the vertices bound
only to that bone's subtree move (those off the rotation axis) and that the
vertices bound to no bone of the subtree do not. When a BVH with the same
stem sits next to the GLB (as `reebrig demo-rig` writes), it is imported
too with Blender's BVH importer: one bone per joint, the frame count of the
file, and at the peak of each joint's test bend that bone (and no other)
rotated by the bend angle. Any failure raises, so that Blender exits 1
(with --python-exit-code 1).
"""

import json
import math
import struct
import sys
import warnings

import numpy

# Debian's Blender 3.4 glTF importer uses numpy.bool, removed in numpy 1.24.
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    if not hasattr(numpy, "bool"):
        numpy.bool = bool

import bpy  # noqa: E402
from mathutils import Quaternion, Vector  # noqa: E402


def glb_json(path):
    with open(path, "rb") as f:
        data = f.read()
    magic, _version, _length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF":
        raise RuntimeError(f"{path}: not a GLB")
    n, kind = struct.unpack_from("<I4s", data, 12)
    if kind != b"JSON":
        raise RuntimeError(f"{path}: first chunk is not JSON")
    return json.loads(data[20 : 20 + n])


def evaluated_world_positions(obj):
    dg = bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(dg)
    m = ev.to_mesh()
    out = [obj.matrix_world @ v.co for v in m.vertices]
    ev.to_mesh_clear()
    return out


def check(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    doc = glb_json(path)
    names = [doc["nodes"][n].get("name", "") for n in doc["skins"][0]["joints"]]
    bpy.ops.import_scene.gltf(filepath=path)
    arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    meshes = [o for o in bpy.data.objects if o.type == "MESH"]
    if len(arms) != 1:
        raise RuntimeError(f"{path}: {len(arms)} armatures, expected 1")
    if len(meshes) != 1:
        raise RuntimeError(f"{path}: {len(meshes)} meshes, expected 1")
    arm, mesh = arms[0], meshes[0]
    bones = arm.data.bones
    if len(bones) != len(names):
        raise RuntimeError(f"{path}: {len(bones)} bones for {len(names)} skin joints")
    missing = [n for n in names if n not in bones]
    if missing:
        raise RuntimeError(f"{path}: joints without a bone of that name: {missing[:5]}")
    groups = {g.name: g.index for g in mesh.vertex_groups}
    no_group = [n for n in names if n not in groups]
    if no_group:
        raise RuntimeError(f"{path}: bones without a vertex group: {no_group[:5]}")

    # Choose the bone: non-root, with a child, with a vertex bound 100 % to it.
    gname = {g.index: g.name for g in mesh.vertex_groups}
    full = set()
    for v in mesh.data.vertices:
        ws = [(gname[g.group], g.weight) for g in v.groups if g.weight > 0]
        if len(ws) == 1 and ws[0][1] > 0.99:
            full.add(ws[0][0])
    choice = [b for b in bones if b.parent is not None and b.children and b.name in full]
    if not choice:
        choice = [b for b in bones if b.children and b.name in full]
    if not choice:
        raise RuntimeError(f"{path}: no bone with a child has a vertex bound 100 % to it")
    bone = choice[0]
    subtree = {bone.name} | {c.name for c in bone.children_recursive}

    rest = evaluated_world_positions(mesh)
    pb = arm.pose.bones[bone.name]
    pb.rotation_mode = "QUATERNION"
    pb.rotation_quaternion = Quaternion(Vector((1.0, 0.0, 0.0)), math.radians(45.0))
    bpy.context.view_layer.update()
    posed = evaluated_world_positions(mesh)

    mw = arm.matrix_world
    pivot = mw @ bone.head_local
    axis = (mw.to_3x3() @ bone.matrix_local.to_3x3() @ Vector((1.0, 0.0, 0.0))).normalized()
    moved = still = wrong = 0
    for v, a, b in zip(mesh.data.vertices, rest, posed):
        used = {gname[g.group] for g in v.groups if g.weight > 0}
        d = (b - a).length
        if used and used <= subtree:
            if (a - pivot).cross(axis).length > 1e-3:
                if d > 1e-4:
                    moved += 1
                else:
                    wrong += 1
        elif not (used & subtree):
            if d > 1e-5:
                wrong += 1
            else:
                still += 1
    if moved == 0 or wrong > 0:
        raise RuntimeError(
            f"{path}: posing bone {bone.name}: {moved} moved, {still} still, {wrong} wrong"
        )
    print(
        f"{path}: Blender {bpy.app.version_string}: armature with {len(bones)} bones = "
        f"{len(names)} skin joints, {len(mesh.vertex_groups)} vertex groups, "
        f"{len(mesh.data.vertices)} vertices; rotating bone {bone.name} 45 deg moved {moved} "
        f"vertices of its subtree and left {still} others still"
    )


def check_bvh(path, bend_degrees=60.0, frames_per_bend=10):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    with open(path) as f:
        text = f.read()
    toks = text.split()
    names = [toks[i + 1] for i, t in enumerate(toks) if t in ("ROOT", "JOINT")]
    frames = int(toks[toks.index("Frames:") + 1])
    # Debian's Blender 3.4 BVH importer opens the file in mode "rU", which
    # Python 3.11 refuses: give its module an open() that drops the "U".
    import builtins

    import io_anim_bvh.import_bvh as import_bvh

    import_bvh.open = lambda f, mode="r", *a, **k: builtins.open(f, mode.replace("U", ""), *a, **k)
    bpy.ops.import_anim.bvh(filepath=path, update_scene_duration=True)
    arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    if len(arms) != 1:
        raise RuntimeError(f"{path}: {len(arms)} armatures after the BVH import")
    arm = arms[0]
    if [b.name for b in arm.data.bones] != names:
        raise RuntimeError(f"{path}: bones {[b.name for b in arm.data.bones][:5]} vs joints {names[:5]}")
    scene = bpy.context.scene
    action = arm.animation_data.action if arm.animation_data else None
    if action is None:
        raise RuntimeError(f"{path}: the BVH import made no action")
    start, end = action.frame_range
    nframes = int(round(end - start)) + 1
    if nframes != frames:
        raise RuntimeError(f"{path}: Blender sees {nframes} frames, the file has {frames}")
    checked = 0
    if frames > 1:
        for k, name in enumerate(names):
            # File frame 0 is the rest pose; joint k peaks at file frame
            # 2 n k + n, which is scene frame start + that.
            scene.frame_set(int(round(start)) + 2 * frames_per_bend * k + frames_per_bend)
            for b in arm.pose.bones:
                angle = math.degrees(b.matrix_basis.to_quaternion().angle)
                want = bend_degrees if b.name == name else 0.0
                if abs(angle - want) > 1e-3:
                    raise RuntimeError(f"{path}: at the peak of {name}, bone {b.name} is rotated {angle:.4f} deg, expected {want}")
            checked += 1
    print(f"{path}: Blender BVH import: {len(names)} bones = {len(names)} joints, {frames} frames, {checked} test bends of {bend_degrees:g} deg found")


files = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
if not files:
    raise SystemExit("usage: blender -b --python blender_check.py -- FILE.glb ...")
import os  # noqa: E402

for f in files:
    check(f)
    bvh = os.path.splitext(f)[0] + ".bvh"
    if os.path.exists(bvh):
        check_bvh(bvh)
print(f"blender_check: {len(files)} file(s) OK")
