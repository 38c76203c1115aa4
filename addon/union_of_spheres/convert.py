# SPDX-License-Identifier: GPL-3.0-or-later
"""Conversion of Blender objects without the operator: the options, the route a mesh takes,
and one work generator (:mod:`.jobs`) per kind of source (mesh, points, volume), all in world
space and without scene changes. The Convert operator (:mod:`.operators`) and the sources
of Match and Morph (:mod:`.match_sources`) use them.
"""

import os
from dataclasses import dataclass, field
from typing import List, NamedTuple, Optional

import bpy
import numpy as np

from . import compat, mesh_data, reduce, stats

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
