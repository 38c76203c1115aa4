# SPDX-License-Identifier: GPL-3.0-or-later
"""Move data between Blender and numpy.

No geometry is computed here: numpy is used only to copy arrays and to apply
object matrices. Meshes read for conversion are returned in WORLD space;
:func:`read_vertices` and :func:`read_radii` give a sphere set's stored
(object-space) values. Arrays are float64 / int32.
"""

import bpy
import numpy as np

RADIUS_ATTRIBUTE = "radius"
NORMAL_ATTRIBUTE = "normal"  # FLOAT_VECTOR POINT attribute: directions of a point cloud
# Blender 3.x reserves "normal" on meshes (mesh.attributes.new returns None), so there a
# mesh's point normals may be stored under this name instead.
NORMAL_FALLBACK_ATTRIBUTE = "uos_normal"


class AttributeKindError(ValueError):
    """An attribute has the right name but the wrong domain or data type."""


def matrix_to_numpy(matrix):
    """A ``mathutils.Matrix`` (4x4) as a float64 numpy array."""
    return np.array([list(row) for row in matrix], dtype=np.float64)


def transform_points(matrix, points):
    """Apply a 4x4 affine matrix to (N, 3) points."""
    m = matrix_to_numpy(matrix) if not isinstance(matrix, np.ndarray) else matrix
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return points @ m[:3, :3].T + m[:3, 3]


def radius_scale(matrix, tolerance=1e-4):
    """How a matrix scales radii: (cube root of |det| of its 3x3, is_uniform).

    ``is_uniform`` is False when the matrix scales differently along different
    directions (its singular values differ by more than ``tolerance``), in which
    case spheres do not stay spheres and the cube root is only an average.
    """
    m = matrix_to_numpy(matrix) if not isinstance(matrix, np.ndarray) else matrix
    linear = m[:3, :3]
    factor = float(abs(np.linalg.det(linear)) ** (1.0 / 3.0))
    singular = np.linalg.svd(linear, compute_uv=False)
    uniform = bool(singular.max() - singular.min() <= tolerance * max(singular.max(), 1e-30))
    return factor, uniform


def evaluated_world_triangles(obj, depsgraph):
    """Triangles of ``obj`` as shown (modifiers, shape keys applied), in world space.

    :returns: (vertices (V, 3) float64, triangles (T, 3) int32). Triangles are
        re-wound when the object matrix mirrors, so outward stays outward.
    """
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        mesh.calc_loop_triangles()
        coords = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", coords)
        triangles = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
        mesh.loop_triangles.foreach_get("vertices", triangles)
    finally:
        evaluated.to_mesh_clear()
    matrix = matrix_to_numpy(evaluated.matrix_world)
    vertices = transform_points(matrix, coords.reshape(-1, 3))
    triangles = triangles.reshape(-1, 3)
    if np.linalg.det(matrix[:3, :3]) < 0.0:
        triangles = triangles[:, [0, 2, 1]]
    return vertices, np.ascontiguousarray(triangles)


def transform_directions(matrix, directions):
    """Normals (N, 3) through a 4x4 matrix: by the inverse-transpose of its 3x3, then
    normalised; zero (or non-finite) rows come out as zero rows.

    :raises numpy.linalg.LinAlgError: a singular matrix (zero scale).
    """
    m = matrix_to_numpy(matrix) if not isinstance(matrix, np.ndarray) else matrix
    directions = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    # d @ (inv(L)^T)^T == d @ inv(L)
    transformed = directions @ np.linalg.inv(m[:3, :3])
    lengths = np.linalg.norm(transformed, axis=1)
    good = np.isfinite(lengths) & (lengths > 0.0)
    result = np.zeros_like(transformed)
    result[good] = transformed[good] / lengths[good, None]
    return result


def _normal_attribute(attributes, count):
    """(name, (count, 3) values) of the FLOAT_VECTOR POINT attribute ``normal`` (else
    ``uos_normal``), or (None, None).

    :raises AttributeKindError: such an attribute of another domain or type.
    """
    for name in (NORMAL_ATTRIBUTE, NORMAL_FALLBACK_ATTRIBUTE):
        attribute = attributes.get(name)
        if attribute is None:
            continue
        if attribute.domain != 'POINT' or attribute.data_type != 'FLOAT_VECTOR':
            raise AttributeKindError(
                f"its '{name}' attribute is {attribute.data_type} on the "
                f"{attribute.domain} domain; it must be a FLOAT_VECTOR point attribute")
        values = np.empty(count * 3, dtype=np.float32)
        attribute.data.foreach_get("vector", values)
        return name, values.reshape(-1, 3).astype(np.float64)
    return None, None


def evaluated_world_points(obj, depsgraph):
    """Points of a mesh or point-cloud object as shown (modifiers applied), in world space,
    with their normals.

    Normals come from the FLOAT_VECTOR POINT attribute ``normal`` (or ``uos_normal``) when
    there is one, else (a mesh with faces) from the vertex normals; they are transformed as normals
    (:func:`transform_directions`).

    :returns: (points (N, 3) float64, normals (N, 3) float64 or None, where the normals
        came from: ``"attribute 'normal'"``, ``"attribute 'uos_normal'"``, ``"vertex
        normals"`` or None).
    :raises AttributeKindError: a ``normal`` attribute of the wrong kind.
    """
    evaluated = obj.evaluated_get(depsgraph)
    matrix = matrix_to_numpy(evaluated.matrix_world)
    normals, origin = None, None
    if obj.type == 'MESH':
        mesh = evaluated.to_mesh()
        try:
            count = len(mesh.vertices)
            coords = np.empty(count * 3, dtype=np.float32)
            mesh.vertices.foreach_get("co", coords)
            name, normals = _normal_attribute(mesh.attributes, count)
            if normals is not None:
                origin = f"attribute '{name}'"
            elif len(mesh.polygons):
                values = np.empty(count * 3, dtype=np.float32)
                mesh.vertices.foreach_get("normal", values)
                normals, origin = values.reshape(-1, 3).astype(np.float64), "vertex normals"
        finally:
            evaluated.to_mesh_clear()
    else:  # POINTCLOUD
        cloud = evaluated.data
        count = len(cloud.points)
        coords = np.empty(count * 3, dtype=np.float32)
        cloud.points.foreach_get("co", coords)
        name, normals = _normal_attribute(cloud.attributes, count)
        if normals is not None:
            origin = f"attribute '{name}'"
    points = transform_points(matrix, coords.reshape(-1, 3))
    if normals is not None:
        normals = transform_directions(matrix, normals)
    return points, normals, origin


def new_mesh_object(name, vertices, triangles, collection):
    """Create and link a mesh object from (V, 3) vertices and (T, 3) triangles."""
    vertices = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(vertices.tolist(), [], triangles.tolist())
    mesh.validate()
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    return obj


def new_sphere_set_mesh(name, centers, radii):
    """A new mesh whose vertices are sphere centres and whose float POINT attribute
    ``radius`` holds the radii (no edges or faces)."""
    centers = np.ascontiguousarray(centers, dtype=np.float32).reshape(-1, 3)
    radii = np.ascontiguousarray(radii, dtype=np.float32).reshape(-1)
    if len(centers) != len(radii):
        raise ValueError(f"{len(centers)} centres but {len(radii)} radii")
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(centers))
    mesh.vertices.foreach_set("co", centers.ravel())
    attribute = mesh.attributes.new(RADIUS_ATTRIBUTE, 'FLOAT', 'POINT')
    attribute.data.foreach_set("value", radii)
    mesh.update()
    return mesh


def add_point_attribute(mesh, name, values):
    """Add the POINT attribute ``name`` to ``mesh``: FLOAT for (V,) values, FLOAT_VECTOR for
    (V, 3) values (stored as float32)."""
    values = np.ascontiguousarray(values, dtype=np.float32)
    if values.shape == (len(mesh.vertices),):
        attribute = mesh.attributes.new(name, 'FLOAT', 'POINT')
        attribute.data.foreach_set("value", values)
    elif values.shape == (len(mesh.vertices), 3):
        attribute = mesh.attributes.new(name, 'FLOAT_VECTOR', 'POINT')
        attribute.data.foreach_set("vector", values.ravel())
    else:
        raise ValueError(f"attribute {name}: shape {values.shape} for {len(mesh.vertices)} points")
    return attribute


def remove_new_object(obj):
    """Undo the creation of ``obj``, made in this operator run: remove it, its action, and its
    mesh or metaball data with theirs (:func:`remove_data`), leaving no orphan data behind."""
    data = obj.data
    action = obj.animation_data.action if obj.animation_data is not None else None
    bpy.data.objects.remove(obj)
    if action is not None:
        bpy.data.actions.remove(action)
    remove_data(data)


def remove_data(data):
    """Remove a mesh or metaball datablock made in this operator run, with its action
    (nothing for None)."""
    if data is None:
        return
    action = data.animation_data.action if getattr(data, "animation_data", None) is not None else None
    if isinstance(data, bpy.types.Mesh):
        bpy.data.meshes.remove(data)
    elif isinstance(data, bpy.types.MetaBall):
        bpy.data.metaballs.remove(data)
    if action is not None:
        bpy.data.actions.remove(action)


def new_sphere_set_object(name, centers, radii, collection):
    """Create and link an object with a :func:`new_sphere_set_mesh`."""
    mesh = new_sphere_set_mesh(name, centers, radii)
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    return obj


def radius_attribute(mesh):
    """The float POINT attribute ``radius`` of a mesh, or None."""
    attribute = mesh.attributes.get(RADIUS_ATTRIBUTE)
    if attribute is None or attribute.domain != 'POINT' or attribute.data_type != 'FLOAT':
        return None
    return attribute


def read_radii(mesh):
    """The ``radius`` values of a sphere-set mesh as float64, or None."""
    attribute = radius_attribute(mesh)
    if attribute is None:
        return None
    values = np.empty(len(attribute.data), dtype=np.float32)
    attribute.data.foreach_get("value", values)
    return values.astype(np.float64)


def read_vertices(mesh):
    """Vertex positions of a mesh (local space) as (V, 3) float64."""
    coords = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", coords)
    return coords.reshape(-1, 3).astype(np.float64)


def inverse_matrix(matrix):
    """The inverse of a 4x4 matrix as a float64 numpy array."""
    m = matrix_to_numpy(matrix) if not isinstance(matrix, np.ndarray) else matrix
    return np.linalg.inv(m)
