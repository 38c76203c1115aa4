# SPDX-License-Identifier: GPL-3.0-or-later
"""Sphere Set to Metaballs: blobby display (thesis 2.2.4; Blinn, Wyvill) with Blender's metaballs.

Blender's ball element adds ``stiffness * (1 - d^2 / radius^2)^3`` to a field whose surface is
at the object's threshold. An element per sphere gets the radius of influence R = r + blend
(at least 1.1 r, so that its stiffness stays within Blender's 10) and the stiffness that puts
a lone element's surface exactly at r: threshold / (1 - r^2 / R^2)^3. Spheres closer than
about the blend merge. On a morph object the elements are keyframed at every frame of the
morph's range from its evaluated geometry, so the blobby morph renders.
"""

import bpy
import numpy as np
from bpy.props import BoolProperty, FloatProperty

from . import compat, jobs, mesh_data, morph_object, native
from .sphere_sets import SphereSetError, is_sphere_set, target_collection, world_spheres

#: Metaball polygonisation slows down with thousands of elements (all in one family are
#: meshed together): above this, the operator asks to simplify first.
ELEMENT_LIMIT = 2000
#: The metaballs' threshold: low, so that stiffness stays within Blender's range for
#: radii of influence close to the spheres'.
THRESHOLD = 0.05


def element_parameters(radii, blend):
    """(radius of influence, stiffness) per sphere radius for a given blend."""
    radii = np.asarray(radii, dtype=np.float64)
    influence = np.maximum(radii + blend, 1.1 * radii)
    stiffness = THRESHOLD / (1.0 - (radii / influence) ** 2) ** 3
    return influence, stiffness


def _default_blend(radii):
    return 0.25 * float(np.median(radii))


def _morph_frames(obj):
    """(centres, radii) of a morph object at each frame of its range, from its evaluated
    geometry (the display modifier off meanwhile, then as it was)."""
    start, end = (int(f) for f in obj["uos_morph_frames"])
    scene = bpy.context.scene
    display = [m for m in obj.modifiers if m != morph_object.morph_modifier(obj)]
    shown = [m.show_viewport for m in display]
    current = scene.frame_current
    frames = []
    try:
        for m in display:
            m.show_viewport = False
        for frame in range(start, end + 1):
            scene.frame_set(frame)
            evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
            mesh = evaluated.data
            centres = mesh_data.read_vertices(mesh)
            radii = mesh_data.read_radii(mesh)
            matrix = mesh_data.matrix_to_numpy(obj.matrix_world)
            frames.append((frame, mesh_data.transform_points(matrix, centres),
                           radii * mesh_data.radius_scale(matrix)[0]))
    finally:
        for m, was in zip(display, shown):
            m.show_viewport = was
        scene.frame_set(current)
    return frames


class OBJECT_OT_uos_sphere_set_to_metaballs(jobs.BackgroundOperator, bpy.types.Operator):
    """Make a Metaball object of each selected sphere set or morph for a blobby display."""

    bl_idname = "object.uos_sphere_set_to_metaballs"
    bl_label = "Sphere Set to Metaballs"
    bl_description = (
        "Make one Metaball object per selected sphere set: an element per sphere whose lone "
        "surface is that sphere, blending with neighbours closer than about Blend. On a morph "
        "object the elements are keyframed through the morph's frames. Sets above "
        f"{ELEMENT_LIMIT} spheres are refused unless Simplify First is on"
    )
    bl_options = {'REGISTER', 'UNDO'}

    blend: FloatProperty(
        name="Blend",
        description="How far beyond each sphere its influence reaches, world units (0: a "
                    "quarter of the median radius)",
        default=0.0, min=0.0, soft_max=1.0, subtype='DISTANCE',
    )
    simplify_first: BoolProperty(
        name="Simplify First",
        description=f"Simplify sphere sets above {ELEMENT_LIMIT} spheres to {ELEMENT_LIMIT} "
                    "first (metaballs slow down with thousands of elements)",
        default=False,
    )

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT' and any(
            is_sphere_set(obj) or morph_object.is_morph_object(obj) for obj in context.selected_objects)

    def _execute(self, context):
        targets = [obj for obj in context.selected_objects
                   if is_sphere_set(obj) or morph_object.is_morph_object(obj)]
        if not targets:
            self.report({'ERROR'}, "Select at least one union-of-spheres or morph object")
            return {'CANCELLED'}
        plans = []
        for obj in targets:
            if morph_object.is_morph_object(obj):
                count = len(obj.data.vertices)
                if count > ELEMENT_LIMIT:
                    self.report({'ERROR'}, f"'{obj.name}' morphs {count} spheres, above the practical "
                                           f"limit of {ELEMENT_LIMIT} metaball elements: rebuild the "
                                           "morph with a smaller Sphere Budget")
                    return {'CANCELLED'}
                plans.append((obj, None))
                continue
            try:
                centres, radii, _matrix, _scale = world_spheres(obj)
            except SphereSetError as ex:
                self.report({'ERROR'}, f"Cannot make metaballs of '{obj.name}': {ex}")
                return {'CANCELLED'}
            if len(radii) > ELEMENT_LIMIT and not self.simplify_first:
                self.report({'ERROR'}, f"'{obj.name}' has {len(radii)} spheres, above the practical "
                                       f"limit of {ELEMENT_LIMIT} metaball elements: turn on Simplify "
                                       "First or simplify it (Object > Simplify Union of Spheres)")
                return {'CANCELLED'}
            plans.append((obj, (centres, radii)))
        if any(s is not None and len(s[1]) > ELEMENT_LIMIT for _obj, s in plans):
            uos = native.load_or_report(self)
            if uos is None:
                return {'CANCELLED'}
            big = [obj for obj, s in plans if s is not None and len(s[1]) > ELEMENT_LIMIT]
            spheres_of = dict(plans)

            def simplify(obj, progress):
                spheres = spheres_of[obj]
                return (yield lambda: uos.simplify(*spheres, count=ELEMENT_LIMIT, progress=progress))

            simplified = yield from jobs.compute_all(
                self, context.window_manager, uos, big, simplify,
                cancelled="Simplifying '{}' was cancelled; nothing was created",
                failed="Cannot simplify '{}'")
            if simplified is None:
                return {'CANCELLED'}
            done = dict(zip(big, simplified))
            plans = [(obj, (done[obj].centers, done[obj].radii) if obj in done else s) for obj, s in plans]

        def make(plan):
            obj, spheres = plan
            frames = _morph_frames(obj) if spheres is None else None
            radii = frames[0][2] if frames else spheres[1]
            blend = self.blend if self.blend > 0.0 else _default_blend(radii)
            return self._make(context, obj, spheres, frames, blend)

        made = jobs.create_all(make, plans)  # all or nothing: a failure leaves the scene as it was
        jobs.select_results(context, targets, made)
        for obj in made:
            self.report({'INFO'}, f"'{obj.name}': {len(obj.data.elements)} metaball elements")
        return {'FINISHED'}

    @staticmethod
    def _make(context, source, spheres, frames, blend):
        """The Metaball object of ``source`` (static spheres, or per-frame ``frames``); on a
        failure what it made is removed and the error raised again."""
        name = f"{source.name} Metaballs"
        centres, radii = spheres if spheres is not None else frames[0][1:]
        mball = bpy.data.metaballs.new(name)
        obj = None
        try:
            mball.threshold = THRESHOLD
            extent = float(np.linalg.norm((centres + radii[:, None]).max(0) - (centres - radii[:, None]).min(0)))
            mball.resolution = max(float(radii.min()) / 2.0, extent / 200.0)
            mball.render_resolution = max(float(radii.min()) / 3.0, extent / 400.0)
            influence, stiffness = element_parameters(radii, blend)
            for c, big, s in zip(centres, influence, stiffness):
                element = mball.elements.new()
                element.co = c
                element.radius = big
                element.stiffness = s
            if frames:
                OBJECT_OT_uos_sphere_set_to_metaballs._keyframe(mball, frames, blend)
            obj = bpy.data.objects.new(name, mball)
            obj["uos_metaball_blend"] = blend
            target_collection(context, source).objects.link(obj)
        except Exception:
            if obj is not None:
                mesh_data.remove_new_object(obj)
            else:
                mesh_data.remove_data(mball)
            raise
        return obj

    @staticmethod
    def _keyframe(mball, frames, blend):
        """Key every element's position, radius and stiffness at every frame."""
        first_frame = frames[0][0]
        for element in mball.elements:
            for path in ("co", "radius", "stiffness"):
                element.keyframe_insert(path, frame=first_frame)
        curves = {(fc.data_path, fc.array_index): fc for fc in compat.action_fcurves(mball)}
        count = len(frames)
        times = np.array([f for f, _c, _r in frames], dtype=np.float64)
        centres = np.stack([c for _f, c, _r in frames])  # (F, T, 3)
        radii = np.stack([r for _f, _c, r in frames])    # (F, T)
        influence, stiffness = element_parameters(radii, blend)
        for i in range(len(mball.elements)):
            series = [(f"elements[{i}].co", k, centres[:, i, k]) for k in range(3)]
            series += [(f"elements[{i}].radius", 0, influence[:, i]),
                       (f"elements[{i}].stiffness", 0, stiffness[:, i])]
            for path, index, values in series:
                fcurve = curves[(path, index)]
                points = fcurve.keyframe_points
                points.add(count - len(points))
                points.foreach_set("co", np.column_stack([times, values]).ravel().astype(np.float32))
                fcurve.update()


CLASSES = (OBJECT_OT_uos_sphere_set_to_metaballs,)
