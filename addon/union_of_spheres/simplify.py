# SPDX-License-Identifier: GPL-3.0-or-later
"""The "Simplify Union of Spheres" and "Measure Union of Spheres" operators.

Simplify works on every selected sphere-set object. Spheres are stored in
object space; they are taken to world space (the object must be scaled
uniformly, or spheres would be ellipsoids), reduced there by ``uos`` (so
Tolerance and the stored distances are world units at that moment), and
written back in the object space of the object they go to. All objects are
computed first; the scene is changed only when every one succeeded.
"""

import time
from dataclasses import dataclass, field
from typing import List, Optional

import bpy
from bpy.props import BoolProperty, EnumProperty, StringProperty

from . import display_nodes, jobs, mesh_data, native, reduce, stats
from .sphere_sets import SphereSetError, is_sphere_set, target_collection, to_object_space, world_spheres

# Custom properties a new simplified object takes over from its original.
_COPIED_KEYS = ("uos_source", "uos_boundary_points", "uos_voxel_size", "uos_method")


@dataclass
class Job:
    """One finished simplification, waiting to be written to the scene."""

    obj: bpy.types.Object
    matrix: object  # (4, 4) float64, the object's world matrix
    scale: float  # the object's uniform world scale
    centers: object  # (M, 3) float64, OBJECT space
    radii: object  # (M,) float64, object space
    reduction: reduce.Reduction  # world units
    measurements: Optional[stats.Measurements]
    fit_source: Optional[bpy.types.Object]
    seconds: float
    warnings: List[str] = field(default_factory=list)


def fit_mesh(obj, override_name, depsgraph):
    """(source object, world (vertices, triangles)) of the mesh a fit of ``obj`` uses.

    :param override_name: name of a mesh object chosen in the operator ('' = the remembered one).
    :raises SphereSetError: when there is no usable mesh.
    """
    if override_name:
        source = bpy.data.objects.get(override_name)
        if source is None:
            raise SphereSetError(f"the source mesh '{override_name}' does not exist")
    else:
        source = obj.get("uos_source")
        if not isinstance(source, bpy.types.Object):
            raise SphereSetError("Fit needs the source mesh, and this sphere set remembers none "
                                "(or it was deleted); choose one in Source Mesh")
    if source.type != 'MESH' or is_sphere_set(source):
        kind = "a sphere set" if is_sphere_set(source) else f"a {source.type.lower()}"
        raise SphereSetError(f"Fit needs a mesh as source, but '{source.name}' is {kind}")
    vertices, triangles = mesh_data.evaluated_world_triangles(source, depsgraph)
    if len(triangles) == 0:
        raise SphereSetError(f"the source mesh '{source.name}' has no faces")
    return source, (vertices, triangles)


def measure_or_warn(uos, centers, radii, progress, name):
    """:func:`stats.measure`, or None with a warning when measuring is not possible."""
    try:
        return stats.measure(uos, centers, radii, progress), None
    except uos.Cancelled:
        raise
    except (stats.MeasureUnavailable, uos.UosError) as ex:
        return None, f"{name}: not measured: {ex}"


def write_reduction(obj, job):
    """Store the reduction facts and measurements of ``job`` on ``obj``."""
    previous = 0.0 if job.reduction.mode in reduce.FIT_MODES else stats.previous_error_total(job.obj)
    stats.store_reduction(obj, job.reduction, job.scale, previous)
    stats.clear_measurements(obj)
    if job.measurements is not None:
        stats.store_measurements(obj, job.measurements)
    obj["uos_sphere_count"] = len(job.radii)
    if job.fit_source is not None:
        obj["uos_source"] = job.fit_source


class OBJECT_OT_uos_simplify(jobs.BackgroundOperator, reduce.ReductionProperties, bpy.types.Operator):
    """Make the selected union-of-spheres objects use fewer spheres."""

    bl_idname = "object.uos_simplify"
    bl_label = "Simplify Union of Spheres"
    bl_description = (
        "Replace the spheres of each selected sphere set by fewer spheres: merge them by "
        "sphericity (the new union contains the old one) or fit a number of spheres to the "
        "source mesh. Makes a new object unless In Place"
    )
    bl_options = {'REGISTER', 'UNDO'}

    mode: EnumProperty(
        name="Mode",
        description="How the number of spheres is reduced",
        items=reduce.MODE_ITEMS,
        default='SPHERICITY',
    )
    in_place: BoolProperty(
        name="In Place",
        description="Replace the spheres of the selected objects instead of making new objects "
                    "(other attributes of their meshes are not kept)",
        default=False,
    )
    source_mesh: StringProperty(
        name="Source Mesh",
        description="Mesh object the fit modes match (empty: the mesh the sphere set was "
                    "converted from)",
        default="",
    )
    measure: BoolProperty(
        name="Measure",
        description="Measure the volume and radius histogram of the result for the sidebar panel",
        default=True,
    )

    @classmethod
    def poll(cls, context):
        return any(is_sphere_set(obj) for obj in context.selected_objects)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(self, "mode")
        self.draw_reduction(layout, self.mode)
        row = layout.row()
        row.active = self.mode in reduce.FIT_MODES
        row.prop_search(self, "source_mesh", bpy.data, "objects")
        layout.prop(self, "in_place")
        layout.prop(self, "measure")

    # -- computing (no scene changes) ------------------------------------------------

    def _inputs(self, obj, depsgraph):
        """World spheres (and the mesh for a fit) of ``obj``; cheap checks only."""
        if self.in_place and (obj.library is not None or obj.override_library is not None):
            raise SphereSetError("it is linked from a library, so it cannot be changed in place")
        centers, radii, matrix, scale = world_spheres(obj)
        fit_source, mesh = None, None
        if self.mode in reduce.FIT_MODES:
            fit_source, mesh = fit_mesh(obj, self.source_mesh, depsgraph)
        return centers, radii, matrix, scale, fit_source, mesh

    def _compute(self, uos, obj, inputs, progress):
        """Work generator (:mod:`.jobs`): the :class:`Job` for ``obj``."""
        start = time.perf_counter()
        centers, radii, matrix, scale, fit_source, mesh = inputs
        try:
            # The object's share of the bar: the reduction, then the measurements.
            reduce_end = 0.9 if self.measure else 1.0
            reduction = yield from self.reduce(uos, self.mode, centers, radii, mesh, progress.part(0.0, reduce_end))
        except reduce.ReductionError as ex:
            raise SphereSetError(str(ex)) from ex
        if len(reduction.radii) == 0:
            raise SphereSetError("the simplification left no spheres")
        local_centers, local_radii = to_object_space(matrix, scale, reduction.centers, reduction.radii)
        warnings = []
        measurements = None
        if self.measure:
            name = obj.name
            measurements, warning = yield from jobs.off_main(
                lambda: measure_or_warn(uos, local_centers, local_radii, progress.part(reduce_end, 1.0), name))
            if warning:
                warnings.append(warning)
        return Job(obj=obj, matrix=matrix, scale=scale, centers=local_centers, radii=local_radii,
                   reduction=reduction, measurements=measurements, fit_source=fit_source,
                   seconds=time.perf_counter() - start, warnings=warnings)

    # -- writing to the scene ----------------------------------------------------------

    @staticmethod
    def _replace_spheres(job):
        obj = job.obj
        old = obj.data
        mesh = mesh_data.new_sphere_set_mesh(old.name, job.centers, job.radii)
        obj.data = mesh
        if old.users == 0:
            name = old.name
            bpy.data.meshes.remove(old)
            mesh.name = name
        write_reduction(obj, job)
        display_nodes.refresh_filter(obj)
        return obj

    @staticmethod
    def _new_object(context, job):
        source = job.obj
        obj = mesh_data.new_sphere_set_object(f"{source.name} Simplified", job.centers, job.radii,
                                              target_collection(context, source))
        try:
            obj.matrix_world = source.matrix_world.copy()
            for key in _COPIED_KEYS:
                if key in source:
                    obj[key] = source[key]
            write_reduction(obj, job)
            display_nodes.add_display_modifier(obj)
            display_nodes.copy_filter(source, obj)
        except Exception:
            mesh_data.remove_new_object(obj)
            raise
        return obj

    def _write_all(self, context, computed):
        if self.in_place:
            return [self._replace_spheres(job) for job in computed]
        created = jobs.create_all(lambda job: self._new_object(context, job), computed)
        jobs.select_results(context, [job.obj for job in computed], created)
        return created

    # -- execute -----------------------------------------------------------------------

    def _execute(self, context):
        targets = []
        for obj in context.selected_objects:
            if is_sphere_set(obj):
                targets.append(obj)
            else:
                self.report({'WARNING'}, f"Skipped '{obj.name}': not a union of spheres")
        if not targets:
            self.report({'ERROR'}, "Select at least one union-of-spheres object to simplify")
            return {'CANCELLED'}
        uos = native.load_or_report(self)
        if uos is None:
            return {'CANCELLED'}

        depsgraph = context.evaluated_depsgraph_get()
        inputs = []
        for obj in targets:  # every cheap check first, so bad input fails before any work
            try:
                inputs.append(self._inputs(obj, depsgraph))
            except SphereSetError as ex:
                self.report({'ERROR'}, f"Cannot simplify '{obj.name}': {ex}")
                return {'CANCELLED'}

        computed = yield from jobs.compute_all(
            self, context.window_manager, uos, targets,
            lambda obj, progress: self._compute(uos, obj, inputs[targets.index(obj)], progress),
            cancelled="Simplifying '{}' was cancelled; nothing was changed",
            failed="Cannot simplify '{}'", errors=(SphereSetError,))
        if computed is None:
            return {'CANCELLED'}

        results = self._write_all(context, computed)
        for job in computed:
            for warning in job.warnings:
                self.report({'WARNING'}, warning)
        for job, obj in zip(computed, results):
            self.report({'INFO'}, f"'{obj.name}': {reduce.describe(job.reduction)}, {job.seconds:.2f} s")
        return {'FINISHED'}


class OBJECT_OT_uos_measure(jobs.BackgroundOperator, bpy.types.Operator):
    """Measure the selected union-of-spheres objects for the sidebar panel."""

    bl_idname = "object.uos_measure"
    bl_label = "Measure Union of Spheres"
    bl_description = (
        "Compute the union volume, area and radius histogram of the selected sphere sets and "
        "store them on the objects, where the sidebar panel shows them"
    )
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return any(is_sphere_set(obj) for obj in context.selected_objects)

    def _execute(self, context):
        targets = [obj for obj in context.selected_objects if is_sphere_set(obj)]
        if not targets:
            self.report({'ERROR'}, "Select at least one union-of-spheres object to measure")
            return {'CANCELLED'}
        uos = native.load_or_report(self)
        if uos is None:
            return {'CANCELLED'}

        def measure(obj, progress):
            if obj.mode == 'EDIT':
                raise SphereSetError("it is in Edit Mode; leave Edit Mode first")
            radii = mesh_data.read_radii(obj.data)
            if radii is None or len(radii) == 0:
                raise SphereSetError("it has no spheres")
            centers = mesh_data.read_vertices(obj.data)
            return obj, (yield lambda: stats.measure(uos, centers, radii, progress))

        results = yield from jobs.compute_all(
            self, context.window_manager, uos, targets, measure,
            cancelled="Measuring '{}' was cancelled; nothing was changed",
            failed="Cannot measure '{}'", errors=(SphereSetError, stats.MeasureUnavailable))
        if results is None:
            return {'CANCELLED'}
        for obj, measurements in results:
            stats.store_measurements(obj, measurements)
        self.report({'INFO'}, f"Measured {len(results)} object(s)")
        return {'FINISHED'}


CLASSES = (OBJECT_OT_uos_simplify, OBJECT_OT_uos_measure)
