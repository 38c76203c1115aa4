# SPDX-License-Identifier: GPL-3.0-or-later
"""The "Convert to Union of Spheres" operator (and helpers the other operators share).

Every selected mesh (evaluated, with modifiers, in world space) and every
selected volume (its .vdb file) is converted by the native ``uos`` module,
optionally simplified or fitted in the same step (:mod:`.reduce`) and measured
for the panel (:mod:`.stats`). All conversions are computed first; objects are
created only when every one succeeded, so a failure leaves the scene as it was.
"""

import os
import time
import traceback
from dataclasses import dataclass, field
from typing import List, Optional

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from . import display_nodes, jobs, mesh_data, native, reduce, stats

CONVERTIBLE_TYPES = {'MESH', 'VOLUME'}


AUTO_MEASURE_LIMIT = 20000  # spheres measured during Convert without being asked


class ConversionError(Exception):
    """A problem with one source object, reported to the user as is."""


@dataclass
class Conversion:
    """One finished conversion, waiting to become an object."""

    source: bpy.types.Object
    centers: object  # (N, 3) float64, world space
    radii: object  # (N,) float64, world units
    boundary_points: int
    voxel_size: float  # world units; 0 for the vertex route
    method: str
    seconds: float
    warnings: List[str] = field(default_factory=list)
    reduction: Optional[reduce.Reduction] = None  # when simplified or fitted in the same step
    measurements: Optional[stats.Measurements] = None


# Stages uos reports, per route (only used to spread the progress bar).
_STAGES = {'VOLUME': 5, 'VERTICES': 2, 'VDB': 4}


def is_sphere_set(obj):
    """True for an object made by this operator (it has the ``uos_sphere_count`` property)."""
    return obj is not None and obj.type == 'MESH' and "uos_sphere_count" in obj


def _volume_path(volume):
    """Absolute path of the .vdb a volume datablock reads at the current frame."""
    if volume.packed_file is not None:
        raise ConversionError("its .vdb is packed into the .blend; unpack it (File > External Data) first")
    path = ""
    grids = getattr(volume, "grids", None)
    if grids is not None and getattr(volume, "is_sequence", False):
        path = grids.frame_filepath  # the file of the current frame of a sequence
    if not path:
        path = volume.filepath
    if not path:
        raise ConversionError("its volume has no file path")
    path = bpy.path.abspath(path, library=volume.library)
    if not os.path.isfile(path):
        raise ConversionError(f"volume file not found: {path}")
    return path


def _grid_list(uos, path):
    """' (grids in the file: ...)' for error messages, or '' when unreadable."""
    try:
        grids = uos.vdb_grids(path)
    except Exception:
        return ""
    names = ", ".join(f"{name} ({kind})" for name, kind in grids) or "none"
    return f" (grids in the file: {names})"


def _target_collection(context, source):
    """The first editable collection of ``source`` (else the scene collection)."""
    for collection in source.users_collection:
        if collection.library is None and getattr(collection, "override_library", None) is None:
            return collection
    return context.scene.collection


@dataclass
class ConvertOptions:
    """The conversion properties of the Convert operator, for converting without it
    (the functions below take the operator itself or one of these)."""

    source: str = 'VOLUME'
    size_mode: str = 'RESOLUTION'
    resolution: int = 128
    voxel_size: float = 0.02
    min_radius: float = 0.0
    grid_name: str = ""
    use_default_threshold: bool = True
    threshold: float = 0.0


def convert_mesh_object(uos, obj, depsgraph, options, progress):
    """Convert the evaluated world-space mesh of ``obj`` (no scene changes).

    :returns: (centers, radii, voxel size, method, ``uos.ConvertResult``, warnings,
        (vertices, triangles)), all in world space.
    :raises ConversionError: a mesh without faces.
    """
    vertices, triangles = mesh_data.evaluated_world_triangles(obj, depsgraph)
    if len(triangles) == 0:
        raise ConversionError("its evaluated mesh has no faces")
    voxel_size = options.voxel_size if options.size_mode == 'VOXEL_SIZE' else 0.0
    result = uos.convert_mesh(
        vertices, triangles,
        source=options.source.lower(),
        voxel_size=voxel_size,
        resolution=options.resolution,
        min_radius=options.min_radius,
        progress=progress,
    )
    method = "level set" if options.source == 'VOLUME' else "mesh vertices"
    return result.centers, result.radii, result.voxel_size, method, result, [], (vertices, triangles)


def convert_volume_object(uos, obj, depsgraph, options, progress):
    """Convert the .vdb file of volume ``obj`` into world space (no scene changes).

    :returns: as :func:`convert_mesh_object`, with ``None`` for the mesh.
    :raises ConversionError: a missing or packed file, zero scale, or a bad grid.
    """
    path = _volume_path(obj.data)
    matrix = obj.evaluated_get(depsgraph).matrix_world
    warnings = []
    if len(obj.modifiers):
        warnings.append(f"{obj.name}: volume modifiers are ignored (the .vdb file is read)")
    scale, uniform = mesh_data.radius_scale(matrix)
    if scale <= 0.0:
        raise ConversionError("its object matrix has zero scale")
    if not uniform:
        warnings.append(f"{obj.name}: non-uniform scale; radii are scaled by the mean "
                        f"factor {scale:.4g}, so the spheres only approximate the scaled volume")
    try:
        result = uos.convert_vdb(
            path,
            grid=options.grid_name,
            threshold=None if options.use_default_threshold else options.threshold,
            min_radius=options.min_radius / scale,
            progress=progress,
        )
    except uos.Cancelled:
        raise
    except uos.UosError as ex:
        raise ConversionError(f"{ex}{_grid_list(uos, path)}") from ex
    centers = mesh_data.transform_points(matrix, result.centers)
    radii = result.radii * scale
    return centers, radii, result.voxel_size * scale, "vdb", result, warnings, None


def conversion_stages(obj, options):
    """How many progress stages ``uos`` reports when converting ``obj`` with ``options``."""
    return _STAGES['VDB'] if obj.type == 'VOLUME' else _STAGES[options.source]


class OBJECT_OT_uos_convert(reduce.ReductionProperties, bpy.types.Operator):
    """Convert the selected meshes and volumes into new union-of-spheres objects."""

    bl_idname = "object.uos_convert"
    bl_label = "Convert to Union of Spheres"
    bl_description = (
        "Make a new object approximating each selected mesh or volume by a union of "
        "spheres (Delaunay spheres of boundary points, Ranjan 1996), optionally simplified or "
        "fitted in the same step. The originals are kept"
    )
    bl_options = {'REGISTER', 'UNDO'}

    source: EnumProperty(
        name="Source",
        description="Where the boundary points of a mesh come from",
        items=(
            ('VOLUME', "Volume (Level Set)",
             "Voxelise the mesh into a level set and use its boundary voxels (robust, any mesh)"),
            ('VERTICES', "Mesh Vertices",
             "Use the mesh vertices themselves (thesis section 3.5; needs a fine, closed mesh)"),
        ),
        default='VOLUME',
    )
    size_mode: EnumProperty(
        name="Size",
        description="How the voxel size of the level set is chosen",
        items=(
            ('RESOLUTION', "Resolution", "Voxels along the longest side of the bounding box"),
            ('VOXEL_SIZE', "Voxel Size", "Voxel edge length in world units"),
        ),
        default='RESOLUTION',
    )
    resolution: IntProperty(
        name="Resolution",
        description="Voxels along the longest side of the object's world bounding box",
        default=128, min=8, max=1024,
    )
    voxel_size: FloatProperty(
        name="Voxel Size",
        description="Voxel edge length in world units",
        default=0.02, min=1e-6, soft_min=1e-4, soft_max=10.0,
        precision=4, subtype='DISTANCE', unit='LENGTH',
    )
    min_radius: FloatProperty(
        name="Min Radius",
        description="Drop inside spheres smaller than this (world units; 0 keeps all)",
        default=0.0, min=0.0, soft_max=1.0,
        precision=4, subtype='DISTANCE', unit='LENGTH',
    )
    grid_name: StringProperty(
        name="Grid",
        description="Grid of the .vdb file to convert (empty: the first scalar grid)",
        default="",
    )
    use_default_threshold: BoolProperty(
        name="Default Threshold",
        description="Use 0 for level sets and 0.5 for fog volumes",
        default=True,
    )
    threshold: FloatProperty(
        name="Threshold",
        description="Iso value of the grid that separates inside from outside",
        default=0.0,
    )
    simplify: EnumProperty(
        name="Simplify",
        description="Simplify or fit the spheres in the same step, as Simplify Union of Spheres "
                    "does (Fit modes: meshes only, fitted to the evaluated mesh)",
        items=(reduce.NONE_ITEM, *reduce.MODE_ITEMS),
        default='NONE',
    )
    measure: BoolProperty(
        name="Measure",
        description="Measure the union volume and radius histogram for the sidebar panel when "
                    "the result has at most 20,000 spheres (larger sets take seconds: the panel's "
                    "Measure button does it on request)",
        default=True,
    )

    @classmethod
    def poll(cls, context):
        return any(obj.type in CONVERTIBLE_TYPES for obj in context.selected_objects)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False

        column = layout.column(heading="Meshes")
        column.prop(self, "source")
        sizing = column.column()
        sizing.active = self.source == 'VOLUME'
        sizing.prop(self, "size_mode")
        if self.size_mode == 'RESOLUTION':
            sizing.prop(self, "resolution")
        else:
            sizing.prop(self, "voxel_size")

        column = layout.column(heading="Volumes")
        column.prop(self, "grid_name")
        column.prop(self, "use_default_threshold")
        row = column.row()
        row.active = not self.use_default_threshold
        row.prop(self, "threshold")

        layout.prop(self, "min_radius")

        column = layout.column(heading="Simplify")
        column.prop(self, "simplify", text="Simplify")
        if self.simplify != 'NONE':
            self.draw_reduction(column, self.simplify)
        layout.prop(self, "measure")

    # -- conversions (no scene changes) ---------------------------------------------

    def _convert(self, uos, obj, depsgraph, progress):
        start = time.perf_counter()
        if self.simplify in reduce.FIT_MODES and obj.type != 'MESH':
            raise ConversionError("Fit needs a mesh, but it is a volume; choose another Simplify mode")
        convert = convert_mesh_object if obj.type == 'MESH' else convert_volume_object
        centers, radii, voxel, method, result, warnings, mesh = convert(uos, obj, depsgraph, self, progress)
        if len(radii) == 0:
            raise ConversionError("no spheres were made (is Min Radius too large, or the object empty?)")
        warnings.extend(f"{obj.name}: {w}" for w in result.warnings)
        reduction = None
        if self.simplify != 'NONE':
            try:
                reduction = self.reduce(uos, self.simplify, centers, radii, mesh, progress)
            except reduce.ReductionError as ex:
                raise ConversionError(str(ex)) from ex
            centers, radii = reduction.centers, reduction.radii
            if len(radii) == 0:
                raise ConversionError("the simplification left no spheres")
        measurements = None
        if self.measure and len(radii) <= AUTO_MEASURE_LIMIT:
            try:  # the new object has the identity matrix: world space is its object space
                measurements = stats.measure(uos, centers, radii, progress)
            except uos.Cancelled:
                raise
            except (stats.MeasureUnavailable, uos.UosError) as ex:
                warnings.append(f"{obj.name}: not measured: {ex}")
        return Conversion(
            source=obj, centers=centers, radii=radii,
            boundary_points=int(result.boundary_point_count), voxel_size=float(voxel),
            method=method, seconds=time.perf_counter() - start, warnings=warnings,
            reduction=reduction, measurements=measurements,
        )

    # -- object creation -----------------------------------------------------------

    @staticmethod
    def _make_object(context, conversion):
        source = conversion.source
        obj = mesh_data.new_sphere_set_object(
            f"{source.name} UoS", conversion.centers, conversion.radii,
            _target_collection(context, source),
        )
        obj["uos_source"] = source
        obj["uos_sphere_count"] = len(conversion.radii)
        obj["uos_boundary_points"] = conversion.boundary_points
        obj["uos_voxel_size"] = conversion.voxel_size
        obj["uos_method"] = conversion.method
        if conversion.reduction is not None:
            stats.store_reduction(obj, conversion.reduction, 1.0)
        if conversion.measurements is not None:
            stats.store_measurements(obj, conversion.measurements)
        display_nodes.add_display_modifier(obj)
        return obj

    def _create_all(self, context, conversions):
        return jobs.create_all(lambda conversion: self._make_object(context, conversion), conversions)

    # -- execute -------------------------------------------------------------------

    def execute(self, context):
        try:
            return self._execute(context)
        except Exception as ex:  # last line of defence: report, never raise into Blender
            traceback.print_exc()
            self.report({'ERROR'}, f"Union of Spheres failed: {type(ex).__name__}: {ex}")
            return {'CANCELLED'}

    def _execute(self, context):
        sources = []
        for obj in context.selected_objects:
            if obj.type not in CONVERTIBLE_TYPES:
                self.report({'WARNING'}, f"Skipped '{obj.name}' ({obj.type.lower()}): "
                                         "only meshes and volumes are converted")
            elif is_sphere_set(obj):
                self.report({'WARNING'}, f"Skipped '{obj.name}': it already is a union of spheres")
            else:
                sources.append(obj)
        if not sources:
            self.report({'ERROR'}, "Select at least one mesh or volume object to convert "
                                   "(sphere sets made by this add-on are skipped)")
            return {'CANCELLED'}

        uos = native.load_or_report(self)
        if uos is None:
            return {'CANCELLED'}

        depsgraph = context.evaluated_depsgraph_get()

        def stages(obj):
            return (conversion_stages(obj, self) + reduce.STAGES.get(self.simplify, 0)
                    + (1 if self.measure else 0))

        conversions = jobs.compute_all(
            self, context.window_manager, uos, sources, stages,
            lambda obj, progress: self._convert(uos, obj, depsgraph, progress),
            cancelled="Conversion of '{}' was cancelled; nothing was created",
            failed="Cannot convert '{}'", errors=(ConversionError,))
        if conversions is None:
            return {'CANCELLED'}

        created = self._create_all(context, conversions)
        jobs.select_results(context, sources, created)

        for conversion in conversions:
            for warning in conversion.warnings:
                self.report({'WARNING'}, warning)
        for conversion, obj in zip(conversions, created):
            voxel = (f"voxel size {conversion.voxel_size:.4g}" if conversion.voxel_size > 0
                     else "no voxels (vertex route)")
            simplified = "" if conversion.reduction is None else f", {reduce.describe(conversion.reduction)}"
            self.report({'INFO'}, (
                f"'{obj.name}': {len(conversion.radii)} spheres from "
                f"{conversion.boundary_points} boundary points, {voxel}{simplified}, "
                f"{conversion.seconds:.2f} s"))
        if len(created) > 1:
            self.report({'INFO'}, (
                f"Union of Spheres: {len(created)} objects, "
                f"{sum(len(c.radii) for c in conversions)} spheres, "
                f"{sum(c.boundary_points for c in conversions)} boundary points"))
        return {'FINISHED'}


CLASSES = (OBJECT_OT_uos_convert,)
