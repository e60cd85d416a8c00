"""Between Blender and reebrig: mesh objects to numpy arrays in world
space, reebrig's skeleton to an armature object, weights to vertex groups,
an armature's deforming bones to the joints `reebrig.skin` takes.

No geometry is computed here beyond what the conversion needs (bone tails,
the world transform): the rig and the weights come from the library.
"""

import re

import bpy
import numpy as np


class Refused(Exception):
    """Input the operators report as an error (nothing changed yet)."""


def world_mesh(obj):
    """`(V, F)` of a mesh object as the viewport shows it without modifiers:
    V (n, 3) float64 in world space (the object's matrix applied), F (m, 3)
    int64, the loop triangles of its polygons. V's rows are the mesh's
    vertices in order, so a vertex id is the same in both."""
    me = obj.data
    n = len(me.vertices)
    if n == 0 or len(me.polygons) == 0:
        raise Refused(f"{obj.name} has no faces: reebrig rigs a surface mesh")
    co = np.empty(n * 3, dtype=np.float32)
    me.vertices.foreach_get("co", co)
    m = np.array(obj.matrix_world, dtype=np.float64)
    v = co.reshape(n, 3).astype(np.float64) @ m[:3, :3].T + m[:3, 3]
    me.calc_loop_triangles()
    tris = np.empty(len(me.loop_triangles) * 3, dtype=np.int32)
    me.loop_triangles.foreach_get("vertices", tris)
    return v, tris.reshape(-1, 3).astype(np.int64)


def selected_vertices(obj):
    """Ids of the mesh's selected vertices (its Edit mode selection)."""
    me = obj.data
    sel = np.zeros(len(me.vertices), dtype=bool)
    me.vertices.foreach_get("select", sel)
    return np.flatnonzero(sel).tolist()


def bone_tails(positions, parents, min_length):
    """A tail per joint: at its child (the one that continues its parent's
    direction best, at the root the one with the most descendants) when it
    has children, else on along the line from its parent's joint, half
    that distance. A bone
    never gets shorter than `min_length` (Blender drops zero-length bones).
    Returns `(tails, chain)`: chain[j] is the child the tail of j is at, or
    -1."""
    p = np.asarray(positions, dtype=np.float64)
    n = len(p)
    children = [[] for _ in range(n)]
    for j, q in enumerate(parents):
        if q >= 0:
            children[q].append(j)
    size = np.ones(n, dtype=np.int64)
    for j in _leaves_first(parents, children):
        if parents[j] >= 0:
            size[parents[j]] += size[j]
    tails, chain = np.empty_like(p), np.full(n, -1, dtype=np.int64)
    for j in range(n):
        up = p[j] - p[parents[j]] if parents[j] >= 0 else None
        if children[j]:
            if up is not None and np.linalg.norm(up) > 0:
                c = max(children[j], key=lambda c: _cosine(up, p[c] - p[j]))
            else:
                c = max(children[j], key=lambda c: size[c])
            d = p[c] - p[j]
            chain[j] = c
        elif up is not None:
            d = 0.5 * up
        else:
            d = np.array([0.0, 0.0, min_length])
        length = np.linalg.norm(d)
        if length < min_length:
            d = np.array([0.0, 0.0, min_length]) if length == 0 else d * (min_length / length)
            chain[j] = -1
        tails[j] = p[j] + d
    return tails, chain


def _cosine(a, b):
    na, nb = np.linalg.norm(a), np.linalg.norm(b)
    return float(a @ b / (na * nb)) if na > 0 and nb > 0 else -1.0


def _leaves_first(parents, children):
    """Joint ids, every joint after all its descendants."""
    order, stack = [], [j for j, q in enumerate(parents) if q < 0]
    while stack:
        j = stack.pop()
        order.append(j)
        stack.extend(children[j])
    return reversed(order)


def build_armature(context, name, collection, positions, parents, names, min_length):
    """A new armature object `name` in `collection`, at the world origin
    (the bones in world space): one bone per joint, head at the joint,
    parented as the skeleton, connected where the child's head is the
    parent's tail. Leaves it active, selected and in Object mode."""
    data = bpy.data.armatures.new(name)
    arm = bpy.data.objects.new(name, data)
    collection.objects.link(arm)
    try:
        for o in list(context.view_layer.objects.selected):
            o.select_set(False)
        arm.select_set(True)
        context.view_layer.objects.active = arm
        tails, chain = bone_tails(positions, parents, min_length)
        bpy.ops.object.mode_set(mode="EDIT")
        bones = []
        for j, n in enumerate(names):
            b = data.edit_bones.new(n)
            if b.name != n:
                raise Refused(f"joint name {n!r} is not a valid Blender bone name (became {b.name!r})")
            b.head, b.tail = positions[j], tails[j]
            bones.append(b)
        for j, q in enumerate(parents):
            if q >= 0:
                bones[j].parent = bones[q]
                bones[j].use_connect = bool(chain[q] == j)
        bpy.ops.object.mode_set(mode="OBJECT")
        if len(data.bones) != len(names):
            raise Refused(f"Blender kept {len(data.bones)} of the {len(names)} bones")
        return arm
    except BaseException:
        remove_object(arm)
        raise


def remove_object(obj):
    """Removes an object made here, and its data, leaving Object mode."""
    if obj.mode != "OBJECT" and bpy.context.view_layer.objects.active == obj:
        bpy.ops.object.mode_set(mode="OBJECT")
    data = obj.data
    bpy.data.objects.remove(obj)
    if data is not None and data.users == 0:
        bpy.data.armatures.remove(data)


def parent_to(obj, arm):
    """Parents `obj` to `arm` keeping where it is, with an Armature
    modifier on `arm` (one is added when none deforms by it). Returns a
    function that puts the parent and the modifiers back as they were."""
    saved = (obj.parent, obj.parent_type, obj.matrix_parent_inverse.copy(), obj.matrix_world.copy())
    world = saved[3]
    obj.parent = arm
    obj.parent_type = "OBJECT"
    obj.matrix_parent_inverse = arm.matrix_world.inverted()
    obj.matrix_world = world
    mod = next((m for m in obj.modifiers if m.type == "ARMATURE" and m.object == arm), None)
    added = mod is None
    if added:
        mod = obj.modifiers.new(name=arm.name, type="ARMATURE")
        mod.object = arm
    mod.use_vertex_groups = True

    def restore():
        if added:
            obj.modifiers.remove(mod)
        obj.parent, obj.parent_type, obj.matrix_parent_inverse = saved[:3]
        obj.matrix_world = saved[3]

    return restore


def set_groups(obj, names, indices, values):
    """One vertex group per name holding the weights given as (n, k) joint
    indices and weights (zero weights skipped); a group of that name is
    emptied first, other groups are left as they are."""
    n = len(obj.data.vertices)
    groups = []
    for name in names:
        g = obj.vertex_groups.get(name)
        if g is None:
            g = obj.vertex_groups.new(name=name)
        else:
            g.remove(range(n))
        groups.append(g)
    for v, (row, w) in enumerate(zip(indices.tolist(), values.tolist())):
        for j, x in zip(row, w):
            if x > 0:
                groups[j].add((v,), x, "ADD")


def snapshot_groups(obj, names):
    """The weights of the groups `names` that exist, to put back on error
    (one pass over the vertices)."""
    index = {obj.vertex_groups[n].index: n for n in names if n in obj.vertex_groups}
    out = {n: [] for n in index.values()}
    if index:
        for v in obj.data.vertices:
            for e in v.groups:
                name = index.get(e.group)
                if name is not None:
                    out[name].append((v.index, e.weight))
    return out, len(obj.data.vertices)


def restore_groups(obj, names, snapshot):
    """Puts the groups `names` back as `snapshot_groups` saw them: groups
    that did not exist are removed."""
    saved, n = snapshot
    for name in names:
        g = obj.vertex_groups.get(name)
        if g is None:
            continue
        if name not in saved:
            obj.vertex_groups.remove(g)
            continue
        g.remove(range(n))
        for v, w in saved[name]:
            g.add((v,), w, "REPLACE")


def armature_joints(arm):
    """The joints `reebrig.skin` takes for an armature's deforming bones, in
    world space: `(positions, parents, names, bones)`. A bone's head is a
    joint whose parent is the nearest deforming ancestor's head; a bone
    whose tail no child starts at also gets a joint at its tail (so that the
    bone itself weighs the mesh along its length). `bones[j]` is the bone
    whose weights column j gives, or None for those tail joints. The names
    given to the library (which refuses whitespace) are the bones' with
    `_` for whitespace, made unique, and `BONE_tail` for the tail joints."""
    deform = [b for b in arm.data.bones if b.use_deform]
    if not deform:
        raise Refused(f"{arm.name} has no deforming bones")
    m = np.array(arm.matrix_world, dtype=np.float64)

    def world(p):
        return np.array(p, dtype=np.float64) @ m[:3, :3].T + m[:3, 3]

    index = {b.name: j for j, b in enumerate(deform)}
    positions, parents, bones = [], [], []
    for b in deform:
        a = b.parent
        while a is not None and a.name not in index:
            a = a.parent
        positions.append(world(b.head_local))
        parents.append(index[a.name] if a is not None else -1)
        bones.append(b)
    roots = [deform[j].name for j, q in enumerate(parents) if q < 0]
    if len(roots) > 1:
        raise Refused(
            f"{arm.name}: reebrig skins one tree of deforming bones; "
            f"{', '.join(roots[:4])} all lack a deforming parent"
        )
    scale = max(float(np.ptp(np.array(positions), axis=0).max()), 1e-9)
    for j, b in enumerate(deform):
        tail = world(b.tail_local)
        near = 1e-6 * scale
        starts = [k for k, q in enumerate(parents) if q == j and np.linalg.norm(positions[k] - tail) < near]
        if not starts:
            positions.append(tail)
            parents.append(j)
            bones.append(None)
    names, used = [], set()
    for j, b in enumerate(bones):
        n = _safe(b.name if b is not None else bones[parents[j]].name + "_tail")
        while n in used:
            n += f"_{j}"
        used.add(n)
        names.append(n)
    return np.array(positions), parents, names, bones


def _safe(name):
    return re.sub(r"\s", "_", name) or "bone"
