# SPDX-License-Identifier: GPL-3.0-or-later
"""The "Convert to Union of Spheres" operator (and helpers the other operators share).

Every selected mesh (evaluated, with modifiers, in world space), point cloud and
volume (its .vdb file) is converted by the native ``uos`` module,
optionally simplified or fitted in the same step (:mod:`.reduce`) and measured
for the panel (:mod:`.stats`). All conversions are computed first; objects are
created only when every one succeeded, so a failure leaves the scene as it was.
"""

import os
import time
from dataclasses import dataclass, field
from typing import List, NamedTuple, Optional

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from . import compat, display_nodes, jobs, mesh_data, native, reduce, stats

# Point-cloud objects exist in Blender 3.x (3.4 included) and 4.x; they take the point route.
# (bpy.data is restricted while add-ons register, so the RNA of BlendData is asked instead.)
HAS_POINT_CLOUDS = compat.HAS_POINT_CLOUDS
CONVERTIBLE_TYPES = {'MESH', 'VOLUME'} | ({'POINTCLOUD'} if HAS_POINT_CLOUDS else set())

# uos_method of the objects made, per route.
METHODS = {'VOLUME': "level set", 'WINDING': "winding number", 'VERTICES': "mesh vertices",
           'RAYCAST': "ray casting", 'POINTS': "point cloud",
           'POINTS_WINDING': "point-cloud winding number"}
# The Source items that are uos mesh routes, by their uos names (uos.routes()); the route
# choice of 'AUTO' is the library's (uos.choose_mesh_route). 'POINTS' and 'POINTS_WINDING'
# are the add-on's own: the points of a mesh or point cloud with normals, by the scan route or
# by the points' winding number (uos.convert_scan's sources "scan" and "winding").
MESH_ROUTES = {"auto": 'AUTO', "volume": 'VOLUME', "winding": 'WINDING', "vertices": 'VERTICES',
               "raycast": 'RAYCAST'}
# Why Automatic took the point route (the library decides every other case).
_NO_FACES_REASON = "mesh without faces"
# The operator's verification items as uos spells them (uos.convert_scan).
VERIFICATIONS = {'AUTO': "auto", 'VIEW_RAYS': "view-rays", 'SIGHT_LINES': "sight-lines",
                 'BOTH': "both", 'NONE': "none"}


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
    voxel_size: float  # world units (ray casting: the ray spacing); 0 for the vertex and point routes
    method: str
    seconds: float
    warnings: List[str] = field(default_factory=list)
    reduction: Optional[reduce.Reduction] = None  # when simplified or fitted in the same step
    measurements: Optional[stats.Measurements] = None
    route_note: str = ""  # e.g. "auto: mesh not closed (12 border edges)"
    verification: str = ""  # scan routes: what verified the spheres ("view-rays", ...)


class Converted(NamedTuple):
    """What :func:`convert_mesh_object`, :func:`convert_points` and
    :func:`convert_volume_object` return, all in world space."""

    centers: object
    radii: object
    voxel_size: float  # ray casting: the ray spacing; 0 for the vertex and point routes
    method: str  # METHODS value, or "vdb"
    result: object  # uos.ConvertResult
    warnings: List[str]
    mesh: Optional[tuple]  # (vertices, triangles) of a mesh with faces, else None
    route: str = ""  # the route taken: a Source item ('VOLUME', 'WINDING', ...) or 'VDB'
    route_reason: str = ""  # why Automatic took it (the library's reason for meshes with faces)


# Stages uos reports, per route (only used to spread the progress bar): volume "mesh to
# level set", "boundary points", "delaunay", "circumspheres", "classify"; .vdb the last four;
# winding number "orient", "distance band", "winding number", "shells", then the volume
# route's last four; vertices "delaunay", "circumspheres"; ray casting "ray casting",
# "delaunay", "circumspheres"; points "delaunay", "circumspheres"; the two scan routes then
# add their verification stages (_VERIFICATION_STAGES: "sight lines" and/or "view rays"; Auto
# runs both for ray casting, whose spacing is known, and sight lines alone for point clouds).
_STAGES = {'VOLUME': 5, 'WINDING': 8, 'VERTICES': 2, 'VDB': 4, 'RAYCAST': 3, 'POINTS': 2,
           'POINTS_WINDING': 10}
_VERIFICATION_STAGES = {'VIEW_RAYS': 1, 'SIGHT_LINES': 1, 'BOTH': 2, 'NONE': 0}


def _verification_stages(route, verification):
    if verification == 'AUTO':
        return 2 if route == 'RAYCAST' else 1
    return _VERIFICATION_STAGES[verification]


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

    source: str = 'VOLUME'  # the operator's default is 'AUTO'; callers here keep the level set
    size_mode: str = 'RESOLUTION'
    resolution: int = 128
    voxel_size: float = 0.02
    views: int = 14
    verification: str = 'AUTO'
    shell_thickness: float = 0.0
    min_radius: float = 0.0
    grid_name: str = ""
    use_default_threshold: bool = True
    threshold: float = 0.0


def mesh_route(uos, source, vertices, triangles):
    """(route, reason) a mesh takes for the Source item ``source``: 'POINTS' and
    'POINTS_WINDING' as asked; for a mesh without faces 'POINTS' for 'AUTO' and
    'POINTS_WINDING' for 'WINDING' (reason "mesh without faces"); every other case is the
    library's choice (``uos.choose_mesh_route``): 'AUTO' gives 'VOLUME' for a closed mesh and
    'WINDING' otherwise, with the library's reason; an explicit route comes back with "".

    :raises ConversionError: a mesh route asked for a mesh without faces.
    """
    if source in ('POINTS', 'POINTS_WINDING'):
        return source, ""
    if len(triangles) == 0:
        if source == 'AUTO':
            return 'POINTS', _NO_FACES_REASON
        if source == 'WINDING':
            return 'POINTS_WINDING', _NO_FACES_REASON
        raise ConversionError("its evaluated mesh has no faces")
    name, reason = uos.choose_mesh_route(vertices, triangles, source=source.lower())
    return MESH_ROUTES[name], reason


def _world_points(obj, depsgraph):
    """(points, unit normals) of ``obj`` in world space for the point route.

    :raises ConversionError: no points, no normals, zero normals or zero scale.
    """
    matrix = mesh_data.matrix_to_numpy(obj.evaluated_get(depsgraph).matrix_world)
    if abs(float(np.linalg.det(matrix[:3, :3]))) <= 1e-30:
        raise ConversionError("its object matrix has zero scale")
    try:
        points, normals, origin = mesh_data.evaluated_world_points(obj, depsgraph)
    except mesh_data.AttributeKindError as ex:
        raise ConversionError(str(ex)) from ex
    if len(points) == 0:
        raise ConversionError("it has no points")
    if normals is None:
        faces = "no faces and " if obj.type == 'MESH' else ""
        raise ConversionError(
            f"it has {faces}no normals for its points: add a FLOAT_VECTOR point attribute "
            f"'{mesh_data.NORMAL_ATTRIBUTE}' with the outward directions (on meshes in Blender "
            f"versions that reserve that name, e.g. 3.4: '{mesh_data.NORMAL_FALLBACK_ATTRIBUTE}')")
    zero = int((~np.any(normals != 0.0, axis=1)).sum())
    if zero:
        raise ConversionError(f"{zero} of its {len(points)} points have a zero or invalid normal ({origin})")
    return points, normals


def points_route(source):
    """The route the points of a point cloud (or of a mesh converted as points) take for the
    Source item ``source``: 'POINTS_WINDING' for Winding Number and Point Cloud (Winding
    Number), 'POINTS' (the scan route) for every other item."""
    return 'POINTS_WINDING' if source in ('WINDING', 'POINTS_WINDING') else 'POINTS'


def convert_points(uos, obj, depsgraph, options, progress):
    """Work generator (:mod:`.jobs`): convert the points of a mesh or point-cloud object with
    their normals, by the scan route (thesis 3.3) or the points' winding number
    (:func:`points_route`); no scene changes.

    :returns: :class:`Converted`, with ``None`` for the mesh.
    """
    points, normals = _world_points(obj, depsgraph)
    route = points_route(options.source)
    if route == 'POINTS_WINDING':
        keywords = dict(
            source="winding",
            voxel_size=options.voxel_size if options.size_mode == 'VOXEL_SIZE' else 0.0,
            resolution=options.resolution,
            shell_thickness=options.shell_thickness,
            min_radius=options.min_radius,
        )
    else:
        keywords = dict(
            source="scan",
            verification=VERIFICATIONS[options.verification],
            views=options.views,
            min_radius=options.min_radius,
        )
    result = yield lambda: uos.convert_scan(uos.RangeScan(points, normals), progress=progress, **keywords)
    voxel = result.voxel_size if route == 'POINTS_WINDING' else 0.0
    return Converted(result.centers, result.radii, voxel, METHODS[route], result, [], None, route)


def convert_mesh_object(uos, obj, depsgraph, options, progress):
    """Work generator (:mod:`.jobs`): convert the evaluated world-space mesh of ``obj`` (no
    scene changes) by the route :func:`mesh_route` gives for ``options.source`` (the
    library's choice for a mesh with faces).

    :returns: :class:`Converted` (``route_reason`` set for 'AUTO').
    :raises ConversionError: a mesh without faces (point route: without normals).
    """
    vertices, triangles = mesh_data.evaluated_world_triangles(obj, depsgraph)
    source = options.source
    route, reason = yield lambda: mesh_route(uos, source, vertices, triangles)
    if route in ('POINTS', 'POINTS_WINDING'):
        converted = yield from convert_points(uos, obj, depsgraph, options, progress)
        mesh = (vertices, triangles) if len(triangles) else None
        return converted._replace(mesh=mesh, route_reason=reason)
    keywords = dict(
        source=route.lower(),  # the uos name of the route chosen (MESH_ROUTES)
        voxel_size=options.voxel_size if options.size_mode == 'VOXEL_SIZE' else 0.0,
        resolution=options.resolution,
        views=options.views,
        verification=VERIFICATIONS[options.verification],
        shell_thickness=options.shell_thickness,
        min_radius=options.min_radius,
    )
    result = yield lambda: uos.convert_mesh(vertices, triangles, progress=progress, **keywords)
    return Converted(result.centers, result.radii, result.voxel_size, METHODS[route], result, [],
                     (vertices, triangles), route, reason)


def convert_volume_object(uos, obj, depsgraph, options, progress):
    """Work generator (:mod:`.jobs`): convert the .vdb file of volume ``obj`` into world space (no scene changes).

    :returns: :class:`Converted`, with ``None`` for the mesh.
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
    keywords = dict(
        grid=options.grid_name,
        threshold=None if options.use_default_threshold else options.threshold,
        min_radius=options.min_radius / scale,
    )
    try:
        result = yield lambda: uos.convert_vdb(path, progress=progress, **keywords)
    except uos.Cancelled:
        raise
    except uos.UosError as ex:
        raise ConversionError(f"{ex}{_grid_list(uos, path)}") from ex
    centers = mesh_data.transform_points(matrix, result.centers)
    radii = result.radii * scale
    return Converted(centers, radii, result.voxel_size * scale, "vdb", result, warnings, None, 'VDB')


def conversion_stages(obj, options):
    """How many progress stages ``uos`` reports when converting ``obj`` with ``options``
    (for 'AUTO', which is decided later, the most of the routes it can take: volume or
    winding number)."""
    if obj.type == 'VOLUME':
        return _STAGES['VDB']
    if obj.type != 'MESH' or options.source == 'POINTS_WINDING':
        route = points_route(options.source)
        if route == 'POINTS_WINDING':
            return _STAGES[route]
        return _STAGES['POINTS'] + _verification_stages('POINTS', options.verification)
    if options.source == 'AUTO':
        return max(_STAGES['VOLUME'], _STAGES['WINDING'])
    if options.source in ('RAYCAST', 'POINTS'):
        return _STAGES[options.source] + _verification_stages(options.source, options.verification)
    return _STAGES[options.source]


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
        converted = yield from convert(uos, obj, depsgraph, self, progress)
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
                reduction = yield from self.reduce(uos, self.simplify, centers, radii, mesh, progress)
            except reduce.ReductionError as ex:
                raise ConversionError(str(ex)) from ex
            centers, radii = reduction.centers, reduction.radii
            if len(radii) == 0:
                raise ConversionError("the simplification left no spheres")
        measurements = None
        if self.measure and len(radii) <= AUTO_MEASURE_LIMIT:
            try:  # the new object has the identity matrix: world space is its object space
                measurements = yield from jobs.off_main(lambda: stats.measure(uos, centers, radii, progress))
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

        def stages(obj):
            return (conversion_stages(obj, self) + reduce.STAGES.get(self.simplify, 0)
                    + (1 if self.measure else 0))

        conversions = yield from jobs.compute_all(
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
