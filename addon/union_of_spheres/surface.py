# SPDX-License-Identifier: GPL-3.0-or-later
"""Mesh from Sphere Set: a closed mesh of a sphere set's union or blobby surface.

The surface is computed by ``uos.union_mesh`` (OpenVDB ParticlesToLevelSet, then
volumeToMesh) or ``uos.blobby_mesh`` (Wyvill soft objects on a grid, thesis 2.2.4) from the
world-space spheres, for every selected sphere set before any object is made; each gives a
new mesh object ``<name> Surface`` in world space.
"""

import bpy
from bpy.props import EnumProperty, FloatProperty

from . import jobs, mesh_data, native
from .sphere_sets import SphereSetError, is_sphere_set, target_collection, world_spheres

SURFACE_ITEMS = (
    ('UNION', "Union", "The exact surface of the union of spheres"),
    ('BLOBBY', "Blobby", "Blended spheres: soft objects whose radius of influence reaches Blend "
                         "beyond each sphere, so spheres closer than about Blend merge smoothly"),
)


class OBJECT_OT_uos_mesh_from_spheres(jobs.BackgroundOperator, bpy.types.Operator):
    """Make a closed mesh of each selected sphere set's union or blobby surface."""

    bl_idname = "object.uos_mesh_from_spheres"
    bl_label = "Mesh from Sphere Set"
    bl_description = (
        "Make a new closed mesh object of each selected sphere set's surface: the exact union "
        "of its spheres, or the blobby surface where close spheres blend. The sphere sets are "
        "kept"
    )
    bl_options = {'REGISTER', 'UNDO'}

    surface: EnumProperty(name="Surface", description="Which surface to mesh", items=SURFACE_ITEMS,
                          default='UNION')
    blend: FloatProperty(
        name="Blend",
        description="Blobby: how far beyond each sphere its influence reaches (world units; "
                    "0: 2% of the sphere set's bounding-box diagonal)",
        default=0.0, min=0.0, soft_max=1.0, subtype='DISTANCE',
    )
    voxel_size: FloatProperty(
        name="Voxel Size",
        description="Sampling voxel size in world units (0: 1/200 of the bounding-box diagonal, "
                    "finer for small spheres)",
        default=0.0, min=0.0, soft_max=1.0, subtype='DISTANCE',
    )
    adaptivity: FloatProperty(
        name="Adaptivity",
        description="0 keeps a polygon per voxel; larger values merge flat regions into fewer "
                    "triangles",
        default=0.0, min=0.0, max=1.0,
    )

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT' and any(is_sphere_set(obj) for obj in context.selected_objects)

    def _execute(self, context):
        targets = [obj for obj in context.selected_objects if is_sphere_set(obj)]
        if not targets:
            self.report({'ERROR'}, "Select at least one union-of-spheres object to mesh")
            return {'CANCELLED'}
        uos = native.load_or_report(self)
        if uos is None:
            return {'CANCELLED'}

        kind, blend, keywords = self.surface, self.blend, dict(voxel_size=self.voxel_size,
                                                               adaptivity=self.adaptivity)

        def surface(obj, progress):
            centers, radii, _matrix, _scale = world_spheres(obj)
            if kind == 'UNION':
                return (yield lambda: uos.union_mesh(centers, radii, progress=progress, **keywords))
            width = blend
            if width <= 0.0:  # default: 2% of the bounding-box diagonal
                lo = (centers - radii[:, None]).min(axis=0)
                hi = (centers + radii[:, None]).max(axis=0)
                width = 0.02 * float(((hi - lo) ** 2).sum() ** 0.5)
            return (yield lambda: uos.blobby_mesh(centers, radii, width, progress=progress, **keywords))

        meshes = yield from jobs.compute_all(
            self, context.window_manager, uos, targets, surface,
            cancelled="Meshing '{}' was cancelled; nothing was created",
            failed="Cannot mesh '{}'", errors=(SphereSetError,))
        if meshes is None:
            return {'CANCELLED'}
        made = []
        for obj, (vertices, triangles) in zip(targets, meshes):
            new = mesh_data.new_mesh_object(f"{obj.name} Surface", vertices, triangles,
                                            target_collection(context, obj))
            made.append(new)
            self.report({'INFO'}, f"'{new.name}': {len(triangles)} triangles ({self.surface.lower()})")
        jobs.select_results(context, targets, made)
        return {'FINISHED'}


CLASSES = (OBJECT_OT_uos_mesh_from_spheres,)
