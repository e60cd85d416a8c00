"""Headless test of the Blender extension (Blender 4.5 as a Python module).

    python blender_extension_test.py ZIP RIGGED_DIR MESH_DIR REEBRIG_BIN OUT_DIR

Installs the extension zip (set BLENDER_USER_RESOURCES to a temporary folder
first), then on an artist-rigged character (RIGGED_DIR/fox.obj, +Y up,
imported as Blender turns it +Z up) and a +Z up mesh (MESH_DIR/tosca_wolf0.off,
given a rotation, a scale and an offset):
- `reebrig.rig_selected`: an armature whose bones are the CLI's joints (same
  count, names, parents; heads at the CLI's joints moved by the object's
  transform), an Armature modifier, vertex groups covering every vertex with
  weights summing to 1, a rotated bone moves its vertices and no others
  (evaluated depsgraph), one undo step removes it all;
- `reebrig.skin_selected` on the artist's skeleton: the bones kept as they
  were, every deforming bone's group, weights summing to 1, undo;
- errors are reports (bpy raises them as RuntimeError "Error: ...") that
  leave the scene as it was: no mesh active, an empty mesh, a library
  failure, a failure while the scene is being changed.
Writes OUT_DIR/blender-fox-rest.png and OUT_DIR/blender-fox-bent.png
(workbench renders, 640x480).
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import traceback
from pathlib import Path

import bpy
import numpy as np
from mathutils import Euler, Matrix, Vector

FAILURES = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        FAILURES.append(what)


def cli_joints(bin_, mesh, flags=()):
    """The joints of `reebrig rig MESH --json` (in the file's coordinates)."""
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([bin_, "rig", str(mesh), "-o", f"{tmp}/r.glb", "--json", f"{tmp}/r.json",
                        "--quiet", *flags], check=True)
        js = json.load(open(f"{tmp}/r.json"))["joints"]
    names = [j["name"] for j in js]
    parents = [-1 if j["parent"] is None else j["parent"] for j in js]
    return names, parents, np.array([j["position"] for j in js], dtype=np.float64)


def scene_state():
    """What an error or an undo must leave as it was."""
    objs = {}
    for o in bpy.data.objects:
        groups = {}
        if o.type == "MESH":
            for g in o.vertex_groups:
                groups[g.name] = sorted((v.index, round(e.weight, 6)) for v in o.data.vertices
                                        for e in v.groups if e.group == g.index)
        objs[o.name] = (o.type, o.parent.name if o.parent else None,
                        tuple(m.type for m in o.modifiers), json.dumps(groups, sort_keys=True),
                        tuple(round(x, 6) for row in o.matrix_world for x in row))
    return objs, sorted(a.name for a in bpy.data.armatures)


def select_only(*objs, active=None):
    for o in list(bpy.context.view_layer.objects):
        if o is not None:
            o.select_set(False)
    for o in objs:
        o.select_set(True)
    bpy.context.view_layer.objects.active = active


def undo():
    w = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=w, screen=w.screen):
        bpy.ops.ed.undo()


def call(op, **props):
    """The operator as the interface runs it (an undo step), its status."""
    return op("EXEC_DEFAULT", True, **props)


def expect_error(what, op, text, **props):
    before = scene_state()
    try:
        call(op, **props)
        check(False, f"{what}: no error reported")
    except RuntimeError as e:
        msg = str(e)
        check(msg.startswith("Error: reebrig: ") and text in msg, f"{what}: reported {msg.strip()!r}")
    after = scene_state()
    check(after == before, f"{what}: the scene is as it was")
    if after != before:
        for k in sorted(set(before[0]) | set(after[0])):
            if before[0].get(k) != after[0].get(k):
                print(f"  {k}: {before[0].get(k)}\n  -> {after[0].get(k)}")
        print("  armatures:", before[1], "->", after[1])


def weights_of(obj, bone_names):
    """(n, b) weights of the groups named after the bones."""
    w = np.zeros((len(obj.data.vertices), len(bone_names)))
    col = {obj.vertex_groups[n].index: k for k, n in enumerate(bone_names) if n in obj.vertex_groups}
    for v in obj.data.vertices:
        for e in v.groups:
            if e.group in col:
                w[v.index, col[e.group]] += e.weight
    return w


def evaluated_positions(obj):
    dg = bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(dg)
    me = ev.to_mesh()
    co = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", co)
    ev.to_mesh_clear()
    m = np.array(obj.matrix_world)
    return co.reshape(-1, 3) @ m[:3, :3].T + m[:3, 3]


def check_skinned(label, obj, arm):
    """Modifier, parent, groups covering every vertex summing to 1, and a
    rotated bone moving its vertices and no others."""
    mods = [m for m in obj.modifiers if m.type == "ARMATURE" and m.object == arm]
    check(len(mods) == 1 and obj.parent == arm, f"{label}: parented, one Armature modifier on {arm.name}")
    bones = [b.name for b in arm.data.bones if b.use_deform]
    w = weights_of(obj, bones)
    sums = w.sum(axis=1)
    check(bool(np.all(np.abs(sums - 1) < 1e-4)),
          f"{label}: every vertex's weights sum to 1 (min {sums.min():.6f}, max {sums.max():.6f})")
    # The bone holding most weight below the root, and the vertices its
    # subtree does not weigh at all.
    mass = w.sum(axis=0)
    k = max((i for i, n in enumerate(bones) if arm.data.bones[n].parent is not None), key=lambda i: mass[i])
    bone = arm.data.bones[bones[k]]
    subtree = {bone.name, *(c.name for c in bone.children_recursive)}
    outside = w[:, [i for i, n in enumerate(bones) if n in subtree]].sum(axis=1) == 0
    rest = evaluated_positions(obj)
    pb = arm.pose.bones[bone.name]
    pb.rotation_mode = "XYZ"
    pb.rotation_euler = Euler((math.radians(45), 0, 0))
    bpy.context.view_layer.update()
    posed = evaluated_positions(obj)
    pb.rotation_euler = Euler((0, 0, 0))
    bpy.context.view_layer.update()
    moved = np.linalg.norm(posed - rest, axis=1)
    size = np.ptp(rest, axis=0).max()
    heavy = w[:, k] > 0.5
    check(bool(heavy.any() and np.all(moved[heavy] > 1e-4 * size)),
          f"{label}: rotating {bone.name} moves the {int(heavy.sum())} vertices it weighs most")
    check(bool(np.all(moved[outside] < 1e-6 * size)),
          f"{label}: ... and none of the {int(outside.sum())} vertices its bones do not weigh")


def file_to_world(obj, path):
    """The affine map from the file's coordinates to the object's world
    ones (an importer may turn the axes in the object's matrix or in the
    vertices): fitted on the vertices, which keep the file's order."""
    import reebrig  # the extension's wheel, installed with it

    vf, _ = reebrig.read_mesh(path)
    vb = evaluated_positions(obj)
    check(vf.shape == vb.shape, f"{obj.name}: Blender kept the file's {len(vf)} vertices")
    a = np.hstack([vf, np.ones((len(vf), 1))])
    m, *_ = np.linalg.lstsq(a, vb, rcond=None)
    err = np.abs(a @ m - vb).max() / np.ptp(vb, axis=0).max()
    check(err < 1e-5, f"{obj.name}: world = an affine map of the file's vertices (error {err:.1e})")
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = m[:3].T, m[3]
    return t


def rig_and_check(label, obj, cli, transform, **props):
    names, parents, positions = cli
    before = scene_state()
    select_only(obj, active=obj)
    check(call(bpy.ops.reebrig.rig_selected, **props) == {"FINISHED"}, f"{label}: rig_selected finished")
    arm = bpy.data.objects.get(f"{obj.name} Rig")
    check(arm is not None and arm.type == "ARMATURE", f"{label}: armature {obj.name} Rig")
    # Blender lists the bones by hierarchy, not as made: compare by name.
    bones = arm.data.bones
    check(len(bones) == len(names) and sorted(b.name for b in bones) == sorted(names),
          f"{label}: {len(bones)} bones named as the CLI's {len(names)} joints")
    if sorted(b.name for b in bones) != sorted(names):
        print("  Blender:", sorted(b.name for b in bones), "\n  CLI:", sorted(names))
        return
    bones = [bones[n] for n in names]
    check([names.index(b.parent.name) if b.parent else -1 for b in bones] == parents,
          f"{label}: the bones' hierarchy is the CLI's")
    heads = np.array([arm.matrix_world @ b.head_local for b in bones])
    want = positions @ np.array(transform)[:3, :3].T + np.array(transform)[:3, 3]
    size = np.ptp(want, axis=0).max()
    err = np.abs(heads - want).max() / size
    check(err < 1e-4,
          f"{label}: heads at the CLI's joints in the object's transform (max error {err:.2e} of the size)")
    check_tails(label, bones, size)
    check_skinned(label, obj, arm)
    undo()
    check(scene_state() == before, f"{label}: one undo removes the armature, modifier, parent and groups")


def check_tails(label, bones, size):
    """Tails at a child's head (or the shortest bone, 1e-3 of the mesh,
    when every child sits on the joint), connected to it; leaves along the
    line from their parent's joint."""
    def close(a, b):
        return (a - b).length < 1e-6 * size

    bad = []
    for b in bones:
        if b.children:
            at = [c for c in b.children if close(b.tail_local, c.head_local)]
            ok = bool(at) or b.length < 1.01e-3 * size
            ok &= all(c in at for c in b.children if c.use_connect) and len(at) <= 1 + len(b.children)
        elif b.parent is not None:
            line = b.head_local - b.parent.head_local
            vec = b.tail_local - b.head_local
            ok = line.length == 0 or vec.normalized().dot(line.normalized()) > 0.999
        else:
            ok = True
        if not ok:
            bad.append(b.name)
    connected = sum(b.use_connect for b in bones)
    check(not bad and connected > 0,
          f"{label}: each tail at a child's head ({connected} connected); leaves along their parent's line"
          + (f" (not: {bad})" if bad else ""))


def options_as_the_cli(label, obj, path, bin_, transform, flags):
    """The cursor as head and the selected vertices as tips give what the
    CLI gives with --head POINT and --features IDS (the point in the file's
    coordinates, the cursor at its place in the world)."""
    import reebrig

    name = obj.name
    names, parents, pos = cli_joints(bin_, path, flags)
    vf, _ = reebrig.read_mesh(path)
    leaves = [j for j in range(len(names)) if j not in parents]
    tips = sorted({int(np.argmin(np.linalg.norm(vf - pos[j], axis=1))) for j in leaves})
    # A head that changes the rig (so that a cursor ignored would show).
    for t in tips:
        head = vf[t]
        with_head = cli_joints(bin_, path, [*flags, "--head", ":".join(repr(float(x)) for x in head)])
        if with_head[0] != names or not np.allclose(with_head[2], pos):
            break
    else:
        check(False, f"{label}: no tip as the head changes the rig")
    bpy.context.scene.cursor.location = Vector((transform @ np.append(head, 1))[:3])
    rig_and_check(f"{label}, 3D cursor as head", obj, with_head, transform, use_cursor_head=True)
    obj = bpy.data.objects[name]  # undo made new Python objects
    sel = np.zeros(len(obj.data.vertices), dtype=bool)
    sel[tips] = True
    obj.data.vertices.foreach_set("select", sel)
    rig_and_check(f"{label}, selected vertices as tips", obj,
                  cli_joints(bin_, path, [*flags, "--features", ",".join(map(str, tips))]),
                  transform, use_selected_tips=True)
    bpy.data.objects[name].data.vertices.foreach_set("select", np.zeros(len(sel), dtype=bool))


def import_fox(rigged_dir):
    bpy.ops.wm.obj_import(filepath=str(rigged_dir / "fox.obj"))
    obj = bpy.context.selected_objects[0]
    obj.name = "fox"
    return obj


def mesh_object(name, v, f):
    me = bpy.data.meshes.new(name)
    me.from_pydata(v.tolist(), [], f.tolist())
    me.update()
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def artist_armature(rig_txt, matrix):
    """An armature of the artist's skeleton (RigNet text), each bone from its
    joint to its first child (leaves along the parent's bone)."""
    names, pos, parent = [], {}, {}
    for line in open(rig_txt):
        t = line.split()
        if t and t[0] == "joints":
            names.append(t[1])
            pos[t[1]] = matrix @ Vector(tuple(float(x) for x in t[2:5]))
        elif t and t[0] == "hier":
            parent[t[2]] = t[1]
    data = bpy.data.armatures.new("artist")
    arm = bpy.data.objects.new("artist", data)
    bpy.context.scene.collection.objects.link(arm)
    select_only(arm, active=arm)
    bpy.ops.object.mode_set(mode="EDIT")
    eb = {}
    for n in names:
        kids = [c for c in names if parent.get(c) == n]
        if kids:
            tail = pos[kids[0]]
        elif n in parent:
            tail = pos[n] + 0.5 * (pos[n] - pos[parent[n]])
        else:
            tail = pos[n] + Vector((0, 0, 0.1))
        if (tail - pos[n]).length < 1e-6:
            tail = pos[n] + Vector((0, 0, 1e-3))
        b = data.edit_bones.new(n)
        b.head, b.tail = pos[n], tail
        eb[n] = b
    for n in names:
        if n in parent:
            eb[n].parent = eb[parent[n]]
    bpy.ops.object.mode_set(mode="OBJECT")
    return arm


def skin_and_check(obj, arm):
    bones_before = [(b.name, tuple(b.head_local), tuple(b.tail_local)) for b in arm.data.bones]
    before = scene_state()
    select_only(obj, arm, active=arm)
    check(call(bpy.ops.reebrig.skin_selected) == {"FINISHED"}, "skin: skin_selected finished")
    check([(b.name, tuple(b.head_local), tuple(b.tail_local)) for b in arm.data.bones] == bones_before,
          "skin: the artist's bones are kept as they were")
    groups = {g.name for g in obj.vertex_groups}
    check(all(b.name in groups for b in arm.data.bones if b.use_deform),
          f"skin: a vertex group per deforming bone ({len(arm.data.bones)})")
    check_skinned("skin", obj, arm)
    undo()
    check(scene_state() == before, "skin: one undo puts the groups back")


def background_job(obj, addon, names):
    """The path the interface takes above 50k vertices: the library on a
    thread of its own, its stage read by the main thread meanwhile."""
    import reebrig

    ops, convert = sys.modules[addon + ".operators"], sys.modules[addon + ".convert"]
    v, f = convert.world_mesh(obj)
    job = ops._Job(lambda progress: reebrig.rig(v, f, progress=progress))
    job.start()
    polled = []
    while job.thread.is_alive():
        polled.append(job.stage)
        job.thread.join(0.001)
    check(job.error is None and list(job.result.joint_names) == names and job.stage == "skin",
          f"thread: the rig of a thread is the operator's, stages polled: {sorted(set(polled))}")


def errors(obj, arm, addon):
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    bpy.context.scene.collection.objects.link(cam)
    select_only(active=None)
    expect_error("nothing active", bpy.ops.reebrig.rig_selected, "make a mesh object active")
    select_only(cam, active=cam)
    expect_error("a camera active", bpy.ops.reebrig.rig_selected, "make a mesh object active")
    expect_error("skin without an armature", bpy.ops.reebrig.skin_selected, "make an armature active")
    empty = mesh_object("empty", np.zeros((0, 3)), np.zeros((0, 3), dtype=int))
    select_only(empty, active=empty)
    expect_error("an empty mesh", bpy.ops.reebrig.rig_selected, "has no faces")
    flat = mesh_object("flat", np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]]), np.array([[0, 1, 2]]))
    select_only(flat, active=flat)
    expect_error("a mesh the library refuses (one degenerate face)", bpy.ops.reebrig.rig_selected,
                 "conditioning: no usable face left")
    select_only(obj, active=obj)
    expect_error("no vertex selected as tips", bpy.ops.reebrig.rig_selected, "no vertex of fox is selected",
                 use_selected_tips=True)
    select_only(obj, arm, active=arm)
    arm.location = (1000, 0, 0)
    bpy.context.view_layer.update()
    expect_error("a skeleton far from the mesh", bpy.ops.reebrig.skin_selected, "joint 'Back' is")
    arm.location = (0, 0, 0)
    bpy.context.view_layer.update()
    # A failure half-way through changing the scene leaves nothing behind.
    convert = sys.modules[addon + ".convert"]
    real = convert.set_groups

    def broken(o, names, *a):
        o.vertex_groups.new(name=names[0])
        raise RuntimeError("set_groups failed on purpose")

    convert.set_groups = broken
    try:
        select_only(obj, active=obj)
        expect_error("a failure while building the rig", bpy.ops.reebrig.rig_selected, "on purpose")
        select_only(obj, arm, active=arm)
        expect_error("a failure while writing the groups", bpy.ops.reebrig.skin_selected, "on purpose")
    finally:
        convert.set_groups = real
    for o in (cam, empty, flat):
        bpy.data.objects.remove(o)


def bone_sticks(arm):
    """A mesh of Blender's octahedral bone shapes at the posed bones (final
    renders draw no armature)."""
    verts, faces = [], []
    for pb in arm.pose.bones:
        h, t = arm.matrix_world @ pb.head, arm.matrix_world @ pb.tail
        axis = t - h
        r = 0.1 * axis.length
        side = axis.orthogonal().normalized() * r
        other = axis.normalized().cross(side)
        mid = h + 0.1 * axis
        k = len(verts)
        verts += [h, t] + [mid + side, mid + other, mid - side, mid - other]
        for i in range(4):
            a, b = k + 2 + i, k + 2 + (i + 1) % 4
            faces += [(k, b, a), (k + 1, a, b)]
    me = bpy.data.meshes.new("bones")
    me.from_pydata([tuple(v) for v in verts], [], faces)
    obj = bpy.data.objects.new("bones", me)
    bpy.context.scene.collection.objects.link(obj)
    obj.color = (0.1, 0.25, 0.9, 1)
    return obj


def render(obj, arm, out_dir):
    """Workbench renders of the rigged mesh at rest and bent."""
    scene = bpy.context.scene
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.resolution_x, scene.render.resolution_y = 640, 480
    scene.render.resolution_percentage = 100
    scene.render.image_settings.color_mode = "RGB"
    scene.render.image_settings.compression = 100
    scene.display.shading.light = "STUDIO"
    scene.display.shading.color_type = "OBJECT"
    scene.display.shading.show_xray = True
    scene.display.shading.xray_alpha = 0.7
    obj.color = (0.85, 0.5, 0.25, 1)
    rest = evaluated_positions(obj)
    lo, hi = rest.min(axis=0), rest.max(axis=0)
    centre, size = Vector((lo + hi) / 2), float(np.linalg.norm(hi - lo))
    cam = bpy.data.objects.new("render camera", bpy.data.cameras.new("render camera"))
    scene.collection.objects.link(cam)
    cam.location = centre + Vector((1.1, -1.5, 0.6)).normalized() * size * 1.3
    cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    paths = []
    for pose in ("rest", "bent"):
        if pose == "bent":
            # Each limb (a bone whose parent forks, and no fork below it) turns
            # 35 degrees at its root.
            for pb in arm.pose.bones:
                chain = all(len(c.children) <= 1 for c in [pb.bone, *pb.bone.children_recursive])
                if pb.parent is not None and len(pb.parent.children) >= 2 and chain:
                    pb.rotation_mode = "XYZ"
                    pb.rotation_euler = Euler((math.radians(35), 0, 0))
            bpy.context.view_layer.update()
        path = out_dir / f"blender-fox-{pose}.png"
        scene.render.filepath = str(path)
        sticks = bone_sticks(arm)
        bpy.ops.render.render(write_still=True)
        bpy.data.objects.remove(sticks)
        check(path.is_file() and path.stat().st_size > 1000, f"render: {path.name}")
        paths.append(path)
    for pb in arm.pose.bones:
        pb.rotation_euler = Euler((0, 0, 0))
    bpy.data.objects.remove(cam)
    return paths


def install(zip_path):
    """Installs and enables the extension as a user does; its module name."""
    bpy.ops.extensions.package_install_files(filepath=str(zip_path.resolve()), repo="user_default",
                                             enable_on_install=True)
    addon = "bl_ext.user_default.reebrig"
    check(addon in sys.modules and hasattr(bpy.ops.reebrig, "rig_selected")
          and hasattr(bpy.ops.reebrig, "skin_selected"),
          f"installed {zip_path.name}: {addon} enabled, its operators registered")
    check(hasattr(bpy.types, "REEBRIG_PT_panel") and bpy.context.scene.reebrig.template == "auto",
          "the sidebar panel and the scene's settings are registered")
    return addon


def main(argv):
    zip_path, rigged_dir, mesh_dir, bin_, out_dir = (Path(a) for a in argv[:5])
    out_dir.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon = install(zip_path)
    bpy.ops.ed.undo_push(message="start")

    fox = import_fox(rigged_dir)
    bpy.ops.ed.undo_push(message="fox")
    fox_map = file_to_world(fox, rigged_dir / "fox.obj")
    fox_cli = cli_joints(str(bin_), rigged_dir / "fox.obj")
    rig_and_check("fox", fox, fox_cli, fox_map)
    background_job(bpy.data.objects["fox"], addon, fox_cli[0])

    import reebrig  # the extension's wheel, installed with it

    v, f = reebrig.read_mesh(mesh_dir / "tosca_wolf0.off")
    wolf = mesh_object("wolf", v, f)
    wolf.matrix_world = (Matrix.Translation((3, -2, 1)) @ Matrix.Rotation(math.radians(30), 4, "Z")
                         @ Matrix.Diagonal((0.02, 0.02, 0.02, 1)))
    bpy.context.view_layer.update()
    bpy.ops.ed.undo_push(message="wolf")
    wolf_map = file_to_world(wolf, mesh_dir / "tosca_wolf0.off")
    rig_and_check("wolf (+Z up, moved, turned, scaled)", wolf,
                  cli_joints(str(bin_), mesh_dir / "tosca_wolf0.off", ["--up", "z"]), wolf_map)
    options_as_the_cli("wolf", bpy.data.objects["wolf"], mesh_dir / "tosca_wolf0.off", str(bin_),
                       wolf_map, ["--up", "z"])

    fox = bpy.data.objects["fox"]
    arm = artist_armature(rigged_dir / "fox_rig.txt", Matrix(fox_map.tolist()))
    bpy.ops.ed.undo_push(message="artist")
    skin_and_check(fox, arm)
    errors(bpy.data.objects["fox"], bpy.data.objects["artist"], addon)

    fox = bpy.data.objects["fox"]
    bpy.data.objects.remove(bpy.data.objects["artist"])
    bpy.data.objects.remove(bpy.data.objects["wolf"])
    select_only(fox, active=fox)
    check(call(bpy.ops.reebrig.rig_selected) == {"FINISHED"}, "render: the fox rigged")
    render(fox, bpy.data.objects["fox Rig"], out_dir)

    print(f"{len(FAILURES)} failure(s)" if FAILURES else "all checks passed")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    try:
        code = main(sys.argv[1:])
    except BaseException:
        traceback.print_exc()
        code = 2
    # bpy as a module can hang in its exit handlers: leave at once.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
