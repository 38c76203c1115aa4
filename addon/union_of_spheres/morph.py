# SPDX-License-Identifier: GPL-3.0-or-later
"""The "Morph Between Objects" operator.

The selected objects, in selection order with the active one last (:mod:`.selection_order`;
the ``order`` property overrides it), are the keys of one morph: their world-space sphere
sets (:mod:`.match_sources`) are matched in turn by ``uos.build_morph``, and one new morph
object (:mod:`.morph_object`) plays it as its Factor is keyframed from 0 to 1 over the
frame range. Everything is computed before the object is made, so a failure leaves the
scene as it was.
"""

import bpy
from bpy.props import EnumProperty, IntProperty, StringProperty

from . import jobs, match_sources, mesh_data, morph_object, selection_order
from .sphere_sets import target_collection

PATH_ITEMS = (
    ('STRAIGHT', "Straight", "Sphere centres move on straight lines"),
    ('ARC', "Arc", "Sphere centres move on circular arcs (screw paths) built from each matched "
                   "pair's local rotation (thesis 6.4.4)"),
)


class OBJECT_OT_uos_morph(jobs.BackgroundOperator, match_sources.MatchProperties, bpy.types.Operator):
    """Morph between the selected objects with one new keyframed union-of-spheres object."""

    bl_idname = "object.uos_morph"
    bl_label = "Morph Between Objects"
    bl_description = (
        "Make one object whose spheres morph from the first selected object through the others "
        "to the active one, keyframed over a frame range. Meshes and volumes are converted and "
        "sets with more spheres than the sphere budget simplified to it, then consecutive "
        "objects are matched sphere to sphere (Ranjan 1996, ch. 6). The originals are kept"
    )
    bl_options = {'REGISTER', 'UNDO'}

    path: EnumProperty(
        name="Path",
        description="How the sphere centres travel between two keys (radii change linearly)",
        items=PATH_ITEMS,
        default='STRAIGHT',
    )
    iterations: IntProperty(
        name="Iterations",
        description="Extra rounds of matching and rigid registration before the final matching "
                    "(thesis 6.4.2)",
        default=0, min=0, soft_max=10, max=100,
    )
    frame_start: IntProperty(
        name="Start Frame",
        description="Frame where the morph starts (Factor 0); the current frame unless set",
        default=1, options={'SKIP_SAVE'},
    )
    frame_length: IntProperty(
        name="Length",
        description="Frames from the first key to the last (Factor 0 to 1)",
        default=48, min=1, soft_max=1000,
    )
    easing: EnumProperty(
        name="Easing",
        description="How the Factor's keyframes interpolate",
        items=morph_object.EASING_ITEMS,
        default='EASE_IN_OUT',
    )
    order: StringProperty(
        name="Order",
        description="Names of the objects to morph between, in order, separated by ';' "
                    "(empty: the selected objects in selection order, the active one last)",
        default="", options={'SKIP_SAVE'},
    )

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT'

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(self, "path")
        self.draw_matching(layout)
        layout.prop(self, "iterations")
        column = layout.column(heading="Animation")
        column.prop(self, "frame_start")
        column.prop(self, "frame_length")
        column.prop(self, "easing")
        self.draw_sources(layout)

    def _keys(self, context):
        """The key objects, or an error message."""
        if self.order.strip():
            try:
                objects = selection_order.objects_from_names(self.order)
            except KeyError as ex:
                return None, f"Order names '{ex.args[0]}', which does not exist"
        else:
            objects = selection_order.ordered_selection(context)
        if len(objects) < 2:
            chosen = f" (only '{objects[0].name}')" if objects else ""
            return None, (f"Morph needs two or more objects{chosen}: select meshes, volumes or "
                          "sphere sets; the active one is the last key")
        return objects, None

    def _execute(self, context):
        keys, problem = self._keys(context)
        problem = problem or self.check_weights()
        if problem:
            self.report({'ERROR'}, problem)
            return {'CANCELLED'}
        if not self.properties.is_property_set("frame_start"):
            self.frame_start = context.scene.frame_current

        loaded = yield from match_sources.sphere_models(self, context, keys, "morph")
        if loaded is None:
            return {'CANCELLED'}
        uos, models = loaded
        names = " -> ".join(f"'{obj.name}'" for obj in keys)
        arrays = [model.arrays() for model in models]
        keywords = dict(path=self.path.lower(), iterations=int(self.iterations), **self.match_keywords())
        morph = yield from jobs.compute_one(
            self, context.window_manager, uos,
            lambda progress: match_sources.with_object_names(
                lambda: uos.build_morph(arrays, progress=progress, **keywords), keys, uos),
            cancelled="Morph was cancelled; nothing was created", failed=f"Cannot morph {names}")
        if morph is None:
            return {'CANCELLED'}

        obj = self._make_object(context, keys, morph)
        jobs.select_results(context, context.selected_objects, [obj])
        scene = context.scene
        end = self.frame_start + self.frame_length
        if end > scene.frame_end:
            scene.frame_end = end
            self.report({'INFO'}, f"Scene end frame set to {end} to show the whole morph")
        distances = ", ".join(f"{d:.4g}" for d in obj["uos_morph_shape_distance"])
        self.report({'INFO'}, (
            f"'{obj.name}': {len(obj.data.vertices)} tracks through "
            f"{', '.join(match_sources.describe(m) for m in models)}; shape distance "
            f"{distances}; frames {self.frame_start}-{end}"))
        return {'FINISHED'}

    def _make_object(self, context, keys, morph):
        """The morph object with its keyframes and custom properties (all or nothing)."""
        name = f"{keys[0].name} to {keys[-1].name} Morph"
        obj = morph_object.new_morph_object(name, morph, target_collection(context, keys[-1]))
        try:
            obj[morph_object.SOURCES_KEY] = [key.name for key in keys]
            obj["uos_morph_shape_distance"] = [float(d) for d in morph.shape_distance]
            obj["uos_morph_path"] = self.path
            obj["uos_morph_frames"] = [self.frame_start, self.frame_start + self.frame_length]
            morph_object.keyframe_factor(obj, self.frame_start, self.frame_length, self.easing,
                                         context.scene.frame_current)
        except Exception:
            mesh_data.remove_new_object(obj)
            raise
        return obj


CLASSES = (OBJECT_OT_uos_morph,)
