"""Blender's bone heat ("With Automatic Weights") on a given skeleton, for
comparison with `reebrig skin`.

    python scripts/blender_bone_heat.py MESH.obj RIG.txt OUT.txt [--tips] [--time FILE]

Runs under Blender as a Python module (bpy 4.5: `python3.11 -m venv v &&
v/bin/pip install bpy==4.5.18`). Reads the OBJ itself (vertex order kept),
welds vertices at exactly the same position (what Merge by Distance does to
a triangle soup: without it bone heat finds no solution), builds one
Blender bone per bone of RIG (a joint's bones run from it to each of its
children and their weights are summed on the joint: the bone-head
convention of glTF and of `reebrig skin`; with --tips a joint without
children also gets a bone, along its parent bone, half its length), runs
`parent_set(type='ARMATURE_AUTO')` and writes a RigNet rig text: RIG's
joints, and one skin line per vertex of MESH as read (empty when bone heat
left it unweighted). --time FILE appends "seconds" of the operator alone.
"""

import sys
import time

import bpy


def read_obj(path):
    verts, faces = [], []
    with open(path, errors="replace") as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                verts.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == "f":
                idx = []
                for tok in t[1:]:
                    i = int(tok.split("/")[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)
                for k in range(1, len(idx) - 1):
                    faces.append((idx[0], idx[k], idx[k + 1]))
    return verts, faces


def read_rig(path):
    names, pos, parent = [], {}, {}
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "joints":
                names.append(t[1])
                pos[t[1]] = tuple(float(x) for x in t[2:5])
            elif t[0] == "hier":
                parent[t[2]] = t[1]
    return names, pos, parent


def main(argv):
    tips = "--tips" in argv
    time_file = argv[argv.index("--time") + 1] if "--time" in argv else None
    mesh_path, rig_path, out_path = [a for a in argv if not a.startswith("--")][:3]
    verts, faces = read_obj(mesh_path)
    names, pos, parent = read_rig(rig_path)

    # Exact weld: vertices at the same position become one.
    rep, welded, of = {}, [], []
    for p in verts:
        if p not in rep:
            rep[p] = len(welded)
            welded.append(p)
        of.append(rep[p])
    wfaces = []
    for t in faces:
        w = tuple(of[i] for i in t)
        if len(set(w)) == 3:
            wfaces.append(w)

    bpy.ops.wm.read_factory_settings(use_empty=True)
    me = bpy.data.meshes.new("mesh")
    me.from_pydata(welded, [], wfaces)
    me.update()
    obj = bpy.data.objects.new("mesh", me)
    bpy.context.scene.collection.objects.link(obj)

    arm_data = bpy.data.armatures.new("armature")
    arm = bpy.data.objects.new("armature", arm_data)
    bpy.context.scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    owner = {}
    children = {n: [c for c in names if parent.get(c) == n] for n in names}
    for n in names:
        ends = [pos[c] for c in children[n]]
        if not ends and tips and n in parent:
            a, b = pos[parent[n]], pos[n]
            ends = [tuple(b[k] + 0.5 * (b[k] - a[k]) for k in range(3))]
        for k, e in enumerate(ends):
            if sum((e[i] - pos[n][i]) ** 2 for i in range(3)) < 1e-18:
                continue
            b = arm_data.edit_bones.new(f"{n}|{k}")
            b.head, b.tail = pos[n], e
            owner[b.name] = n
    bpy.ops.object.mode_set(mode="OBJECT")

    bpy.ops.object.select_all(action="DESELECT")
    obj.select_set(True)
    arm.select_set(True)
    bpy.context.view_layer.objects.active = arm
    t0 = time.perf_counter()
    bpy.ops.object.parent_set(type="ARMATURE_AUTO")
    seconds = time.perf_counter() - t0
    if time_file:
        with open(time_file, "a") as f:
            f.write(f"{mesh_path}\t{len(welded)}\t{len(owner)}\t{seconds:.3f}\n")

    group_joint = {g.index: owner.get(g.name) for g in obj.vertex_groups}
    index = {n: i for i, n in enumerate(names)}
    rows = []
    for v in me.vertices:
        row = {}
        for g in v.groups:
            j = group_joint.get(g.group)
            if j is not None and g.weight > 0:
                row[j] = row.get(j, 0.0) + g.weight
        rows.append(row)

    root = [n for n in names if n not in parent][0]
    with open(out_path, "w") as f:
        for n in names:
            f.write(f"joints {n} {pos[n][0]!r} {pos[n][1]!r} {pos[n][2]!r}\n")
        f.write(f"root {root}\n")
        for n in names:
            if n in parent:
                f.write(f"hier {parent[n]} {n}\n")
        for v in range(len(verts)):
            row = rows[of[v]]
            total = sum(row.values())
            parts = [f"skin {v}"]
            for j in sorted(row, key=lambda j: index[j]):
                parts.append(f"{j} {row[j] / total!r}")
            f.write(" ".join(parts) + "\n")


if __name__ == "__main__":
    main(sys.argv[1:])
