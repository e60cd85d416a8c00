"""The operators: rig the active mesh (`reebrig.rig_selected`), skin the
selected meshes to the active armature (`reebrig.skin_selected`).

Each computes everything with the library first and changes the scene only
once that succeeded; an error is a report and leaves the scene as it was.
Run from the interface on a mesh above `BACKGROUND_VERTICES` vertices, the
library runs on a thread of its own (it releases the GIL) while the status
bar shows its stage; from a script (`bpy.ops.reebrig.rig_selected()`) it
runs at once. Either way the result is one undo step.
"""

import sys
import threading
import time

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty

from . import convert
from .convert import Refused

#: Meshes with more vertices are rigged on a thread, with progress shown.
BACKGROUND_VERTICES = 50_000

#: The options are not remembered from call to call: the panel passes them
#: all, and a script gets the defaults unless it says otherwise.
_SKIP = {"SKIP_SAVE"}

_TEMPLATES = [
    ("auto", "Auto", "The template of the class found (biped, quadruped), or none"),
    ("biped", "Biped", "The biped template"),
    ("quadruped", "Quadruped", "The quadruped template"),
    ("none", "None", "The skeleton of the shape as found, generic names"),
]
_NAMES = [
    ("semantic", "Semantic", "pelvis, spine, hip.L, ..."),
    ("mixamo", "Mixamo", "mixamorig:Hips, ... (bipeds)"),
]
_SUBDIVIDE = [
    ("untemplated", "Where no template", "Extra joints where the limbs bend, unless a biped or quadruped template applies"),
    ("none", "None", "One bone per limb segment found"),
    ("auto", "Auto", "Extra joints along long limbs"),
]
_WEIGHTS = [
    ("bone-heat", "Bone heat", "Bone heat on the rig's own skeleton (as Skin to Active Armature)"),
    ("heat", "Heat", "Heat diffusion from the bones, seeded by the sweep (smooth)"),
    ("blend", "Blend", "Distance-based blend between neighbouring bones"),
    ("rigid", "Rigid", "Each vertex to one bone"),
]


def _fraction(name, default, description):
    """A property in [0, 1] of the field's range (alpha, beta)."""
    return FloatProperty(
        options=_SKIP, name=name, default=default, min=0.0, max=1.0, description=description
    )


def _reebrig():
    """The bundled library, imported when first used so that the add-on
    registers (and reports) even where the wheel cannot load."""
    try:
        import reebrig
    except ImportError as e:
        raise Refused(f"the reebrig library could not be loaded: {e}") from e
    return reebrig


class _Job:
    """The library call of an operator, run now or on a thread; `stage` is
    the stage running, `result` or `error` what came of it."""

    def __init__(self, work):
        self.work, self.stage, self.result, self.error = work, "starting", None, None
        self.started = time.perf_counter()
        self.thread = None

    def progress(self, stage):
        self.stage = stage

    def run(self):
        try:
            self.result = self.work(self.progress)
        except BaseException as e:  # also a Rust panic: reported, never raised into Blender
            self.error = e

    def start(self):
        self.thread = threading.Thread(target=self.run, name="reebrig", daemon=True)
        self.thread.start()

    def seconds(self):
        return time.perf_counter() - self.started


class _Runner:
    """What the two operators share: run the job now or on a thread, then
    `finish` (the scene changes) or report the error."""

    _job = None
    _timer = None

    def execute(self, context):
        try:
            work = self.prepare(context)
        except Exception as e:  # nothing changed yet: report, never raise
            return self.fail(_message(e))
        return self.done(context, self._run_now(work))

    def invoke(self, context, event):
        try:
            work = self.prepare(context)
        except Exception as e:
            return self.fail(_message(e))
        if self._vertices < BACKGROUND_VERTICES:
            return self.done(context, self._run_now(work))
        self._job = _Job(work)
        self._job.start()
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.2, window=context.window)
        wm.modal_handler_add(self)
        self._status(context, "starting")
        return {"RUNNING_MODAL"}

    @staticmethod
    def _run_now(work):
        job = _Job(work)
        job.run()
        return job

    def modal(self, context, event):
        if event.type != "TIMER":
            return {"PASS_THROUGH"}  # Blender stays usable meanwhile
        job = self._job
        if job.thread.is_alive():
            self._status(context, job.stage)
            return {"RUNNING_MODAL"}
        context.window_manager.event_timer_remove(self._timer)
        context.workspace.status_text_set(None)
        return self.done(context, job)

    def _status(self, context, stage):
        context.workspace.status_text_set(
            f"reebrig: {self._what} ({self._vertices} vertices): {stage}, {self._job.seconds():.0f} s"
        )

    def done(self, context, job):
        if job.error is not None:
            return self.fail(_message(job.error))
        try:
            summary = self.finish(context, job.result)
        except Exception as e:  # finish has undone its changes: report, never raise
            return self.fail(_message(e))
        self.report({"INFO"}, f"reebrig: {summary} in {job.seconds():.1f} s")
        return {"FINISHED"}

    def fail(self, message):
        self.report({"ERROR"}, f"reebrig: {message}")
        return {"CANCELLED"}


def _message(e):
    """The library's message (or the add-on's); with the kind of error
    when it is neither."""
    r = sys.modules.get("reebrig")
    if isinstance(e, Refused) or (r is not None and isinstance(e, r.ReebrigError)):
        return str(e)
    return f"{type(e).__name__}: {e}"


def _object_mode(context):
    """Leaves Edit mode (keeping its selection) so that the scene can change."""
    obj = context.active_object
    if obj is not None and obj.mode != "OBJECT":
        bpy.ops.object.mode_set(mode="OBJECT")


class REEBRIG_OT_rig_selected(_Runner, bpy.types.Operator):
    """Rig the active mesh: an armature fitted inside it, and skin weights"""

    bl_idname = "reebrig.rig_selected"
    bl_label = "Rig Selected Mesh"
    bl_options = {"REGISTER", "UNDO"}

    template: EnumProperty(options=_SKIP, name="Template", items=_TEMPLATES, default="auto")
    names: EnumProperty(options=_SKIP, name="Names", items=_NAMES, default="semantic")
    alpha_auto: BoolProperty(
        options=_SKIP, name="Automatic Alpha", default=True, description="Choose alpha from the shape"
    )
    alpha: _fraction("Alpha", 0.05, "Remove branches lighter than this fraction of the field's range")
    beta: _fraction("Beta", 0.01, "Merge saddles closer than this fraction of the field's range (twin legs)")
    subdivide: EnumProperty(options=_SKIP, name="Subdivision", items=_SUBDIVIDE, default="untemplated")
    weights: EnumProperty(options=_SKIP, name="Weights", items=_WEIGHTS, default="bone-heat")
    use_cursor_head: BoolProperty(
        options=_SKIP,
        name="3D Cursor as Head",
        default=False,
        description="The head is where the 3D cursor is",
    )
    use_selected_tips: BoolProperty(
        options=_SKIP,
        name="Selected Vertices as Tips",
        default=False,
        description="The limb tips are the vertices selected in Edit mode",
    )

    _what = "rigging"

    def rig_options(self, context, obj):
        """The library's options from the operator's properties."""
        o = {
            "template": self.template,
            "names": self.names,
            "alpha": "auto" if self.alpha_auto else self.alpha,
            "beta": self.beta,
            "subdivide": self.subdivide,
            "weights": self.weights,
        }
        if self.use_cursor_head:
            o["head"] = tuple(context.scene.cursor.location)
        if self.use_selected_tips:
            tips = convert.selected_vertices(obj)
            if not tips:
                raise Refused(f"no vertex of {obj.name} is selected: select the limb tips in Edit mode")
            o["features"] = tips
        return o

    def prepare(self, context):
        obj = context.active_object
        if obj is None or obj.type != "MESH":
            raise Refused("make a mesh object active (the active object is not a mesh)")
        _object_mode(context)
        v, f = convert.world_mesh(obj)
        options = self.rig_options(context, obj)
        r = _reebrig()
        self._obj_name, self._vertices = obj.name, len(v)
        self._extent = float((v.max(axis=0) - v.min(axis=0)).max())
        return lambda progress: r.rig(v, f, progress=progress, **options)

    def finish(self, context, rig):
        obj = bpy.data.objects.get(self._obj_name)
        if obj is None or obj.type != "MESH" or len(obj.data.vertices) != self._vertices:
            raise Refused(f"{self._obj_name} changed while it was being rigged")
        names = list(rig.joint_names)
        collection = obj.users_collection[0] if obj.users_collection else context.scene.collection
        arm = convert.build_armature(
            context,
            f"{obj.name} Rig",
            collection,
            rig.joint_positions,
            [int(p) for p in rig.parents],
            names,
            1e-3 * max(self._extent, 1e-9),
        )
        snapshot = convert.snapshot_groups(obj, names)
        restore = None
        try:
            obj.select_set(True)
            restore = convert.parent_to(obj, arm)
            convert.set_groups(obj, names, rig.weight_indices, rig.weight_values)
        except BaseException:
            convert.restore_groups(obj, names, snapshot)
            if restore is not None:
                restore()
            convert.remove_object(arm)
            raise
        kind = rig.morphology.get("class", "?")
        return f"{len(names)} bones ({kind}) on {obj.name}"


class REEBRIG_OT_skin_selected(_Runner, bpy.types.Operator):
    """Skin the selected meshes to the active armature's deforming bones (its skeleton kept as is)"""

    bl_idname = "reebrig.skin_selected"
    bl_label = "Skin to Active Armature"
    bl_options = {"REGISTER", "UNDO"}

    tip_weights: BoolProperty(
        options=_SKIP,
        name="Weights at Tips",
        default=False,
        description="Bones without children also weigh the mesh beyond their tail",
    )

    _what = "skinning"

    def prepare(self, context):
        arm = context.active_object
        if arm is None or arm.type != "ARMATURE":
            raise Refused("make an armature active and select the meshes to skin (as for Ctrl+P)")
        meshes = [o for o in context.selected_objects if o.type == "MESH"]
        if not meshes:
            raise Refused(f"select the meshes to skin to {arm.name} (none is selected)")
        _object_mode(context)
        positions, parents, names, bones = convert.armature_joints(arm)
        skeleton = (positions, parents, names)
        arrays = [(o.name, *convert.world_mesh(o)) for o in meshes]
        r = _reebrig()
        self._arm_name, self._vertices = arm.name, sum(len(v) for _, v, _ in arrays)
        self._bones = [b.name if b is not None else None for b in bones]
        self._parents = parents
        tips = self.tip_weights

        def work(progress):
            out = []
            for name, v, f in arrays:
                progress(name)
                out.append((name, len(v), r.skin(v, f, skeleton, tip_weights=tips)))
            return out

        return work

    def finish(self, context, results):
        arm = bpy.data.objects.get(self._arm_name)
        if arm is None:
            raise Refused(f"{self._arm_name} was removed while skinning")
        keep = [j for j, b in enumerate(self._bones) if b is not None]
        names = [self._bones[j] for j in keep]
        done = []
        for name, n, w in results:
            obj = bpy.data.objects.get(name)
            if obj is None or len(obj.data.vertices) != n:
                raise Refused(f"{name} changed while it was being skinned")
            # A tail joint's weights (with tip_weights) belong to its bone.
            for t, b in enumerate(self._bones):
                if b is None:
                    w[:, self._parents[t]] += w[:, t]
            done.append((obj, w[:, keep]))
        undo = []
        try:
            for obj, w in done:
                snapshot = convert.snapshot_groups(obj, names)
                undo.append(lambda o=obj, s=snapshot: convert.restore_groups(o, names, s))
                order = (-w).argsort(axis=1, kind="stable")[:, :4]
                values = w[np.arange(len(w))[:, None], order]
                convert.set_groups(obj, names, order, values)
                undo.append(convert.parent_to(obj, arm))
        except BaseException:
            for restore in reversed(undo):
                restore()
            raise
        return f"{len(done)} mesh(es) skinned to {len(names)} bones of {arm.name}"

CLASSES = (REEBRIG_OT_rig_selected, REEBRIG_OT_skin_selected)
