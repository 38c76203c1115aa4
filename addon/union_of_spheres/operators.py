# SPDX-License-Identifier: GPL-3.0-or-later
"""The "Convert to Union of Spheres" operator (the conversions it runs: :mod:`.convert`).

Every selected mesh (evaluated, with modifiers, in world space), point cloud and
volume (its .vdb file) is converted by the native ``uos`` module,
optionally simplified or fitted in the same step (:mod:`.reduce`) and measured
for the panel (:mod:`.stats`). All conversions are computed first; objects are
created only when every one succeeded, so a failure leaves the scene as it was.
"""

import time

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from . import display_nodes, jobs, mesh_data, native, reduce, stats
from .convert import (AUTO_MEASURE_LIMIT, CONVERTIBLE_TYPES, HAS_POINT_CLOUDS, METHODS, Conversion, ConversionError,
                      convert_mesh_object, convert_points, convert_volume_object)
from .sphere_sets import is_sphere_set, target_collection


class OBJECT_OT_uos_convert(jobs.BackgroundOperator, reduce.ReductionProperties, bpy.types.Operator):
    """Convert the selected meshes, point clouds and volumes into new union-of-spheres objects."""

    bl_idname = "object.uos_convert"
    bl_label = "Convert to Union of Spheres"
    bl_description = (
        "Make a new object approximating each selected mesh, point cloud or volume by a union of "
        "spheres (Delaunay spheres of boundary points, Ranjan 1996), optionally simplified or "
        "fitted in the same step. The originals are kept"
    )
    bl_options = {'REGISTER', 'UNDO'}

    source: EnumProperty(
        name="Source",
        description="Where the boundary points of a mesh come from (point-cloud objects always "
                    "use their points)",
        items=(
            ('AUTO', "Automatic",
             "Volume (level set) for closed meshes, winding number for every other mesh with "
             "faces (the library's choice), point cloud for meshes without faces"),
            ('VOLUME', "Volume (Level Set)",
             "Voxelise the mesh into a level set and use its boundary voxels (thesis section "
             "3.2; needs a closed mesh: the flood fill leaks through holes)"),
            ('WINDING', "Winding Number",
             "A level set whose inside is decided by the generalized winding number: works on "
             "open meshes, meshes with holes, triangle soups and flipped or overlapping parts; "
             "sheets that enclose nothing become shells (Shell Thickness)"),
            ('VERTICES', "Mesh Vertices",
             "Use the mesh vertices themselves (thesis section 3.5; needs a fine, closed mesh)"),
            ('RAYCAST', "Ray Casting",
             "Cast parallel rays from several view directions and use their first hits (thesis "
             "section 3.4): works on open meshes, meshes with holes, triangle soups and several parts"),
            ('POINTS', "Point Cloud",
             "Use the points with their normals: a FLOAT_VECTOR point attribute 'normal' (or "
             "'uos_normal'), else the vertex normals of a mesh with faces (thesis section 3.3)"),
            ('POINTS_WINDING', "Point Cloud (Winding Number)",
             "Use the points with their normals as a surface: each point stands for the area "
             "around it and inside is where their winding number exceeds 1/2; holes in the "
             "sampling are spanned, sheets of points become shells (point clouds take this route "
             "for Winding Number too)"),
        ),
        default='AUTO',
    )
    size_mode: EnumProperty(
        name="Size",
        description="How the voxel size of the level set (Volume, Winding Number) or the ray "
                    "spacing (Ray Casting) is chosen",
        items=(
            ('RESOLUTION', "Resolution",
             "Voxels or rays along the longest side of the bounding box"),
            ('VOXEL_SIZE', "Voxel Size",
             "Voxel edge length or distance between rays, in world units"),
        ),
        default='RESOLUTION',
    )
    resolution: IntProperty(
        name="Resolution",
        description="Voxels (Volume, Winding Number) or rays (Ray Casting) along the longest "
                    "side of the object's world bounding box",
        default=128, min=8, max=1024,
    )
    voxel_size: FloatProperty(
        name="Voxel Size",
        description="Voxel edge length (Volume, Winding Number) or distance between parallel "
                    "rays (Ray Casting), in world units",
        default=0.02, min=1e-6, soft_min=1e-4, soft_max=10.0,
        precision=4, subtype='DISTANCE', unit='LENGTH',
    )
    views: IntProperty(
        name="Views",
        description="View directions ray casting uses: 6 = cube faces, 14 = faces and corners, "
                    "26 = faces, corners and edges, other counts a Fibonacci lattice (point "
                    "clouds: the directions of the View Rays verification)",
        default=14, min=2, max=1000, soft_max=100,
    )
    verification: EnumProperty(
        name="Verification",
        description="How the spheres that passed the four-dot-product test are checked against "
                    "what was seen, to remove outside spheres it cannot detect (Ray Casting and "
                    "Point Cloud)",
        items=(
            ('AUTO', "Automatic",
             "Sight lines, then view rays too when the sample spacing is known (ray casting); "
             "sight lines alone for point clouds"),
            ('VIEW_RAYS', "View Rays",
             "Ray-cast the spheres from the views; a sphere hit first where no point lies within "
             "2 x the spacing is removed (point clouds: estimated spacing)"),
            ('SIGHT_LINES', "Sight Lines",
             "Remove every sphere crossed by the segment from a point towards where it was seen "
             "from (along its normal for point clouds)"),
            ('BOTH', "Both", "Sight lines, then view rays"),
            ('NONE', "None",
             "The four-dot-product test alone (fastest; may keep outside spheres)"),
        ),
        default='AUTO',
    )
    shell_thickness: FloatProperty(
        name="Shell Thickness",
        description="Winding Number: sheets (surfaces that enclose nothing) become shells this "
                    "thick (0: 2 voxels). Ray Casting: surfaces seen from both sides, such as "
                    "sheets or walls seen through holes, become shells this thick (0: 2 x the ray "
                    "spacing)",
        default=0.0, min=0.0, soft_max=1.0,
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
        sizing.active = self.source in ('AUTO', 'VOLUME', 'WINDING', 'RAYCAST', 'POINTS_WINDING')
        sizing.prop(self, "size_mode")
        if self.size_mode == 'RESOLUTION':
            sizing.prop(self, "resolution")
        else:
            sizing.prop(self, "voxel_size")
        scan = column.column()
        scan.active = (self.source in ('AUTO', 'RAYCAST', 'POINTS')
                       or any(obj.type == 'POINTCLOUD' for obj in context.selected_objects))
        scan.prop(self, "views")
        scan.prop(self, "verification")
        shell = column.row()
        shell.active = self.source in ('AUTO', 'WINDING', 'RAYCAST', 'POINTS_WINDING')
        shell.prop(self, "shell_thickness")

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
        """Work generator (:mod:`.jobs`): the :class:`Conversion` of ``obj``."""
        start = time.perf_counter()
        if self.simplify in reduce.FIT_MODES and obj.type != 'MESH':
            raise ConversionError("Fit needs a mesh, but it is a volume; choose another Simplify mode")
        convert = {'MESH': convert_mesh_object, 'VOLUME': convert_volume_object}.get(obj.type, convert_points)
        # The object's share of the bar: the conversion, then the simplification, the measurements.
        reduce_end = 1.0 - (0.1 if self.measure else 0.0)
        convert_end = reduce_end - (0.4 if self.simplify != 'NONE' else 0.0)
        converted = yield from convert(uos, obj, depsgraph, self, progress.part(0.0, convert_end))
        centers, radii, voxel, method, result, warnings, mesh = converted[:7]
        route = converted.route
        route_note = (f"auto: {converted.route_reason}"
                      if obj.type == 'MESH' and self.source == 'AUTO' and converted.route_reason else "")
        if self.simplify in reduce.FIT_MODES and mesh is None:
            raise ConversionError("Fit needs a mesh with faces, but it was converted as a point cloud; "
                                  "choose another Simplify mode")
        if len(radii) == 0:
            raise ConversionError("no spheres were made (is Min Radius too large, or the object empty?)")
        warnings.extend(f"{obj.name}: {w}" for w in result.warnings)
        reduction = None
        if self.simplify != 'NONE':
            try:
                reduction = yield from self.reduce(uos, self.simplify, centers, radii, mesh,
                                                   progress.part(convert_end, reduce_end))
            except reduce.ReductionError as ex:
                raise ConversionError(str(ex)) from ex
            centers, radii = reduction.centers, reduction.radii
            if len(radii) == 0:
                raise ConversionError("the simplification left no spheres")
        measurements = None
        if self.measure and len(radii) <= AUTO_MEASURE_LIMIT:
            try:  # the new object has the identity matrix: world space is its object space
                measurements = yield from jobs.off_main(
                    lambda: stats.measure(uos, centers, radii, progress.part(reduce_end, 1.0)))
            except uos.Cancelled:
                raise
            except (stats.MeasureUnavailable, uos.UosError) as ex:
                warnings.append(f"{obj.name}: not measured: {ex}")
        return Conversion(
            source=obj, centers=centers, radii=radii,
            boundary_points=int(result.boundary_point_count), voxel_size=float(voxel),
            method=method, seconds=time.perf_counter() - start, warnings=warnings,
            reduction=reduction, measurements=measurements, route_note=route_note,
            verification=str(result.verification) if route in ('RAYCAST', 'POINTS') else "",
        )

    # -- object creation -----------------------------------------------------------

    @staticmethod
    def _make_object(context, conversion):
        source = conversion.source
        obj = mesh_data.new_sphere_set_object(
            f"{source.name} UoS", conversion.centers, conversion.radii,
            target_collection(context, source),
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

    # -- execute (jobs.BackgroundOperator: execute runs here, invoke in the background) --

    def _execute(self, context):
        sources = []
        for obj in context.selected_objects:
            if obj.type not in CONVERTIBLE_TYPES:
                kinds = "meshes, point clouds and volumes" if HAS_POINT_CLOUDS else "meshes and volumes"
                self.report({'WARNING'}, f"Skipped '{obj.name}' ({obj.type.lower()}): "
                                         f"only {kinds} are converted")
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

        conversions = yield from jobs.compute_all(
            self, context.window_manager, uos, sources,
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
            if conversion.method == METHODS['RAYCAST']:
                voxel = f"ray spacing {conversion.voxel_size:.4g}"
            elif conversion.voxel_size > 0:
                voxel = f"voxel size {conversion.voxel_size:.4g}"
            elif conversion.method == METHODS['POINTS']:
                voxel = "no voxels (point route)"
            else:
                voxel = "no voxels (vertex route)"
            route = conversion.method + (f" ({conversion.route_note})" if conversion.route_note else "")
            verified = f", verified by {conversion.verification}" if conversion.verification else ""
            simplified = "" if conversion.reduction is None else f", {reduce.describe(conversion.reduction)}"
            self.report({'INFO'}, (
                f"'{obj.name}': {len(conversion.radii)} spheres by {route} from "
                f"{conversion.boundary_points} boundary points, {voxel}{verified}{simplified}, "
                f"{conversion.seconds:.2f} s"))
        if len(created) > 1:
            self.report({'INFO'}, (
                f"Union of Spheres: {len(created)} objects, "
                f"{sum(len(c.radii) for c in conversions)} spheres, "
                f"{sum(c.boundary_points for c in conversions)} boundary points"))
        return {'FINISHED'}


CLASSES = (OBJECT_OT_uos_convert,)
