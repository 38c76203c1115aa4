"""Mesh from Sphere Set: closed meshes of the union and the blobby surface, in world space."""

import bpy
import numpy as np
import pytest

from bl_helpers import select_only


def _sphere_set(name, centers, radii, location=(0.0, 0.0, 0.0)):
    """A sphere-set object as Convert makes them (vertices + ``radius``, ``uos_sphere_count``)."""
    from union_of_spheres import mesh_data
    obj = mesh_data.new_sphere_set_object(name, np.asarray(centers, float), np.asarray(radii, float),
                                          bpy.context.scene.collection)
    obj["uos_sphere_count"] = len(radii)
    obj.location = location
    return obj


def _world(obj):
    m = np.array([list(row) for row in obj.matrix_world])
    v = np.array([m[:3, :3] @ np.array(p.co) + m[:3, 3] for p in obj.data.vertices])
    t = np.array([list(p.vertices) for p in obj.data.polygons])
    return v, t


def _volume(v, t):
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


@pytest.mark.parametrize("surface", ["UNION", "BLOBBY"])
def test_mesh_of_a_lone_sphere_is_that_sphere_in_world_space(surface):
    obj = _sphere_set("Lone", [[0.0, 0.0, 0.0]], [0.5], location=(1.0, 2.0, 3.0))
    bpy.context.view_layer.update()
    select_only(obj)
    assert bpy.ops.object.uos_mesh_from_spheres(surface=surface, blend=0.1, voxel_size=0.01) == {'FINISHED'}
    made = bpy.context.active_object
    assert made.name == f"{obj.name} Surface" and made != obj
    v, t = _world(made)
    assert np.abs(np.linalg.norm(v - [1, 2, 3], axis=1) - 0.5).max() < 0.01
    assert _volume(v, t) == pytest.approx(4 / 3 * np.pi * 0.125, rel=0.02)
    assert obj.name in bpy.data.objects  # the sphere set is kept


def test_union_mesh_volume_matches_the_measure():
    import uos
    centers = np.array([[0.0, 0, 0], [0.9, 0, 0], [0.4, 0.7, 0.1]])
    radii = np.array([0.6, 0.5, 0.4])
    obj = _sphere_set("Three", centers, radii)
    bpy.context.view_layer.update()
    select_only(obj)
    assert bpy.ops.object.uos_mesh_from_spheres(surface='UNION', voxel_size=0.01) == {'FINISHED'}
    v, t = _world(bpy.context.active_object)
    assert _volume(v, t) == pytest.approx(uos.measure_union(centers, radii).volume, rel=0.01)


def test_nothing_selected_is_a_clear_error_and_changes_nothing():
    before = set(bpy.data.objects.keys())
    select_only()
    assert not bpy.ops.object.uos_mesh_from_spheres.poll()
    assert set(bpy.data.objects.keys()) == before
