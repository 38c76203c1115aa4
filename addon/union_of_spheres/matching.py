# SPDX-License-Identifier: GPL-3.0-or-later
"""The "Shape Distance" and "Register to Active" operators (thesis 6.4).

Both take the world-space sphere sets of the selected objects (:mod:`.match_sources`) and
compute everything before changing the scene.

* Shape Distance reports ``uos.distance_matrix`` for every selected pair and keeps the
  table in the scene's custom property ``uos_shape_distances`` (a group: ``names``, the
  objects in selection order; ``matrix``, the M x M distances row by row; ``weights``;
  ``alignment``) for the sidebar panel (:func:`distance_table`).
* Register to Active moves every selected object onto the active one: ``uos.register_spheres``
  gives the matrix M taking the object's world-space spheres onto the active object's, and
  the object's world matrix becomes M times it (undoable).
"""

import bpy
import mathutils
from bpy.props import FloatProperty, EnumProperty, IntProperty

from . import jobs, match_sources, selection_order

TABLE_KEY = "uos_shape_distances"


def store_distance_table(scene, names, matrix, weights, alignment):
    """Keep a distance table (``matrix`` M x M, ``names`` M) on ``scene``."""
    scene[TABLE_KEY] = {
        "names": list(names),
        "matrix": [float(value) for row in matrix for value in row],
        "weights": [float(w) for w in weights],
        "alignment": alignment,
    }


def distance_table(scene):
    """(names, rows of distances, weights, alignment) stored on ``scene``, or None."""
    table = scene.get(TABLE_KEY)
    if table is None:
        return None
    names = [str(name) for name in table.get("names", ())]
    values = [float(v) for v in table.get("matrix", ())]
    if not names or len(values) != len(names) ** 2:
        return None
    rows = [values[i * len(names):(i + 1) * len(names)] for i in range(len(names))]
    return names, rows, [float(w) for w in table.get("weights", ())], str(table.get("alignment", ""))


class OBJECT_OT_uos_shape_distance(jobs.BackgroundOperator, match_sources.MatchProperties, bpy.types.Operator):
    """Report the shape distance between every pair of selected objects."""

    bl_idname = "object.uos_shape_distance"
    bl_label = "Shape Distance"
    bl_description = (
        "Match the spheres of every pair of selected objects (meshes and volumes converted, "
        "sets above the sphere budget simplified to it) and report their normalised shape "
        "distance, the mean distance of matched spheres (0 for equal shapes, thesis 6.4.2); "
        "the table is shown in the sidebar panel"
    )
    bl_options = {'REGISTER', 'UNDO'}

    iterations: IntProperty(
        name="Iterations",
        description="Extra rounds of matching and rigid registration before the final matching "
                    "(thesis 6.4.2)",
        default=0, min=0, soft_max=10, max=100,
    )

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT'

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        self.draw_matching(layout)
        layout.prop(self, "iterations")
        self.draw_sources(layout)

    def _execute(self, context):
        objects = selection_order.ordered_selection(context)
        if len(objects) < 2:
            chosen = f" (only '{objects[0].name}' is selected)" if objects else ""
            self.report({'ERROR'}, f"Shape Distance needs two or more selected objects{chosen}")
            return {'CANCELLED'}
        problem = self.check_weights()
        if problem:
            self.report({'ERROR'}, problem)
            return {'CANCELLED'}
        loaded = yield from match_sources.sphere_models(self, context, objects, "compare")
        if loaded is None:
            return {'CANCELLED'}
        uos, models = loaded
        arrays = [model.arrays() for model in models]
        keywords = dict(iterations=int(self.iterations), **self.match_keywords())
        matrix = yield from jobs.compute_one(
            self, context.window_manager, uos,
            lambda progress: match_sources.with_object_names(
                lambda: uos.distance_matrix(arrays, progress=progress, **keywords), objects, uos),
            cancelled="Shape Distance was cancelled; nothing was changed",
            failed="Cannot compute the shape distances")
        if matrix is None:
            return {'CANCELLED'}
        names = [obj.name for obj in objects]
        store_distance_table(context.scene, names, matrix, self.weights(), self.alignment)
        for i in range(len(names)):
            for j in range(i + 1, len(names)):
                self.report({'INFO'}, f"'{names[i]}' - '{names[j]}': shape distance {matrix[i][j]:.4g}")
        return {'FINISHED'}


KIND_ITEMS = (
    ('RIGID', "Rigid", "Rotation and translation"),
    ('SIMILARITY', "Similarity", "Rotation, translation and uniform scale"),
    ('AFFINE', "Affine", "Any affine map (shear and non-uniform scale too; sphere sets then "
                         "show ellipsoids as spheres)"),
)


class OBJECT_OT_uos_register_to_active(jobs.BackgroundOperator, match_sources.MatchProperties,
                                       bpy.types.Operator):
    """Move each selected object onto the active one by matching their spheres."""

    bl_idname = "object.uos_register_to_active"
    bl_label = "Register to Active"
    bl_description = (
        "Transform each selected object so that it lies on the active object: their spheres "
        "are aligned (by their moments, or as they are with Keep Transforms), then matched and "
        "a rigid, similarity or affine transform is fitted by least squares to the closest "
        "matches, repeating match and fit until it converges (thesis 6.4.1). Only the objects' "
        "transforms change"
    )
    bl_options = {'REGISTER', 'UNDO'}

    kind: EnumProperty(
        name="Transform",
        description="Which transforms the registration may find",
        items=KIND_ITEMS,
        default='SIMILARITY',
    )
    max_iterations: IntProperty(
        name="Max Iterations",
        description="Rounds of matching and fitting at most (fewer when it converges)",
        default=20, min=1, soft_max=50, max=1000,
    )
    trim: FloatProperty(
        name="Trim",
        description="Each fit uses this fraction of the matched pairs, the closest ones "
                    "(trimmed least squares: far pairs between two samplings pull the fit off)",
        default=0.5, min=0.05, max=1.0,
    )
    # Registration matches by position (the thesis's registration example used no feature
    # term): same properties as the other matching operators, other defaults.
    weight_size: match_sources.size_weight_property(0.0)
    weight_feature: match_sources.feature_weight_property(0.0)

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT' and context.active_object is not None

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(self, "kind")
        self.draw_matching(layout)
        layout.prop(self, "max_iterations")
        layout.prop(self, "trim")
        self.draw_sources(layout)

    def _execute(self, context):
        target = context.active_object
        moving = [obj for obj in selection_order.ordered_selection(context) if obj != target]
        if target is None or not moving:
            self.report({'ERROR'}, "Register to Active needs an active object and one or more "
                                   "other selected objects to move onto it")
            return {'CANCELLED'}
        problem = self.check_weights()
        if problem:
            self.report({'ERROR'}, problem)
            return {'CANCELLED'}
        for obj in moving:
            parent = target.parent
            while parent is not None and parent != obj:
                parent = parent.parent
            if parent is obj:
                self.report({'ERROR'}, f"Cannot register '{obj.name}' to '{target.name}': the "
                                       "active object is its child and would move with it")
                return {'CANCELLED'}
            if obj.library is not None or getattr(obj, "override_library", None) is not None:
                self.report({'ERROR'}, f"Cannot register '{obj.name}': it is linked from a "
                                       "library, so its transform cannot be changed")
                return {'CANCELLED'}
        loaded = yield from match_sources.sphere_models(self, context, [target, *moving], "register")
        if loaded is None:
            return {'CANCELLED'}
        uos, models = loaded
        goal = models[0]
        keywords = dict(kind=self.kind.lower(), max_iterations=int(self.max_iterations),
                        trim=float(self.trim), **self.match_keywords())

        def register(obj, _progress):
            model = models[moving.index(obj) + 1]
            return (yield lambda: uos.register_spheres(*model.arrays(), *goal.arrays(), **keywords))

        found = yield from jobs.compute_all(
            self, context.window_manager, uos, moving, register,
            cancelled="Registering '{}' was cancelled; nothing was moved",
            failed=f"Cannot register '{{}}' to '{target.name}'")
        if found is None:
            return {'CANCELLED'}
        for obj, registration in zip(moving, found):
            matrix = mathutils.Matrix([list(map(float, row)) for row in registration.matrix])
            obj.matrix_world = matrix @ obj.matrix_world
            converged = "converged" if registration.converged else "did not converge"
            rounds = f"{registration.iterations} iteration{'' if registration.iterations == 1 else 's'}"
            self.report({'INFO'}, (
                f"'{obj.name}' registered to '{target.name}' ({self.kind.lower()}): RMS "
                f"{registration.rms:.4g}, {rounds} ({converged}), "
                f"shape distance {registration.shape_distance:.4g}"))
        return {'FINISHED'}


CLASSES = (OBJECT_OT_uos_shape_distance, OBJECT_OT_uos_register_to_active)
