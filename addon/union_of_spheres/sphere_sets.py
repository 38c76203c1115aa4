# SPDX-License-Identifier: GPL-3.0-or-later
"""Sphere-set objects (meshes whose vertices are sphere centres with a ``radius`` point
attribute, made by Convert, Simplify and Fit) as every operator reads and writes them: which
objects are sphere sets, their spheres in world space and back, and where new objects go.
"""

from . import mesh_data


class SphereSetError(Exception):
    """A sphere-set object that cannot be used as it is, reported to the user as is."""


def is_sphere_set(obj):
    """True for an object made by Convert, Simplify or Fit (it has the ``uos_sphere_count`` property)."""
    return obj is not None and obj.type == 'MESH' and "uos_sphere_count" in obj


def target_collection(context, source):
    """The collection an object made from ``source`` goes to: the first editable collection
    of ``source`` (else the scene collection)."""
    for collection in source.users_collection:
        if collection.library is None and getattr(collection, "override_library", None) is None:
            return collection
    return context.scene.collection


def world_spheres(obj):
    """(world centres, world radii, matrix, scale) of a sphere-set object.

    :raises SphereSetError: no ``radius`` attribute, no spheres, Edit Mode, or a
        matrix that is not a uniform scale (times rotation and translation).
    """
    if obj.mode == 'EDIT':
        raise SphereSetError("it is in Edit Mode; leave Edit Mode first")
    radii = mesh_data.read_radii(obj.data)
    if radii is None:
        raise SphereSetError("its mesh has no float point attribute 'radius'")
    if len(radii) == 0:
        raise SphereSetError("it has no spheres")
    local = mesh_data.read_vertices(obj.data)
    if len(local) != len(radii):
        raise SphereSetError(f"{len(local)} vertices but {len(radii)} radii")
    matrix = mesh_data.matrix_to_numpy(obj.matrix_world)
    scale, uniform = mesh_data.radius_scale(matrix)
    if scale <= 0.0:
        raise SphereSetError("its object matrix has zero scale")
    if not uniform:
        sx, sy, sz = (abs(v) for v in obj.matrix_world.to_scale())
        raise SphereSetError(f"it is scaled non-uniformly ({sx:.4g}, {sy:.4g}, {sz:.4g}), so its "
                            "spheres are ellipsoids; give it a uniform scale first")
    return mesh_data.transform_points(matrix, local), radii * scale, matrix, scale


def to_object_space(matrix, scale, centers, radii):
    """World-space spheres in the object space of ``matrix`` (uniform ``scale``)."""
    inverse = mesh_data.inverse_matrix(matrix)
    return mesh_data.transform_points(inverse, centers), radii / scale
