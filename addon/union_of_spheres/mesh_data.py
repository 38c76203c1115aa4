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
