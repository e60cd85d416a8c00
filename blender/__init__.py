"""reebrig for Blender: rig the selected mesh automatically (an armature
fitted inside it, with skin weights), or skin it to the selected armature.

The 3D View's sidebar has a "reebrig" tab with the options and the two
operators, `reebrig.rig_selected` and `reebrig.skin_selected`. All geometry
is computed by the bundled reebrig library (its wheel is in ./wheels); this
add-on only converts Blender's data to arrays and back.
"""

import bpy
from bpy.props import PointerProperty

from . import operators
from .operators import REEBRIG_OT_rig_selected, REEBRIG_OT_skin_selected

#: The rig operator's options the panel keeps between runs.
RIG_OPTIONS = (
    "template",
    "names",
    "alpha_auto",
    "alpha",
    "beta",
    "subdivide",
    "weights",
    "use_cursor_head",
    "use_selected_tips",
)


def _settings_class():
    """The scene's settings: the rig operator's own properties, so that
    the panel and the operator's redo panel show the same options."""
    annotations = {k: REEBRIG_OT_rig_selected.__annotations__[k] for k in RIG_OPTIONS}
    annotations["tip_weights"] = REEBRIG_OT_skin_selected.__annotations__["tip_weights"]
    return type("ReebrigSettings", (bpy.types.PropertyGroup,), {"__annotations__": annotations})


ReebrigSettings = _settings_class()


class REEBRIG_PT_panel(bpy.types.Panel):
    """The "reebrig" tab of the 3D View's sidebar."""

    bl_label = "reebrig"
    bl_idname = "REEBRIG_PT_panel"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "reebrig"

    def draw(self, context):
        s = context.scene.reebrig
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        box = layout.box()
        box.label(text="Rig the active mesh", icon="ARMATURE_DATA")
        for name in ("template", "names", "subdivide", "weights"):
            box.prop(s, name)
        box.prop(s, "alpha_auto")
        row = box.row()
        row.enabled = not s.alpha_auto
        row.prop(s, "alpha")
        box.prop(s, "beta")
        box.prop(s, "use_cursor_head")
        box.prop(s, "use_selected_tips")
        obj = context.active_object
        row = box.row()
        row.enabled = obj is not None and obj.type == "MESH"
        op = row.operator(REEBRIG_OT_rig_selected.bl_idname, icon="OUTLINER_OB_ARMATURE")
        for name in RIG_OPTIONS:
            setattr(op, name, getattr(s, name))
        box = layout.box()
        box.label(text="Skin selected meshes to the active armature", icon="MOD_ARMATURE")
        box.prop(s, "tip_weights")
        row = box.row()
        row.enabled = obj is not None and obj.type == "ARMATURE"
        op = row.operator(REEBRIG_OT_skin_selected.bl_idname, icon="GROUP_VERTEX")
        op.tip_weights = s.tip_weights


CLASSES = (ReebrigSettings, *operators.CLASSES, REEBRIG_PT_panel)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.Scene.reebrig = PointerProperty(type=ReebrigSettings)


def unregister():
    del bpy.types.Scene.reebrig
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
