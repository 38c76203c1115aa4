"""Shape Distance and Register to Active.

Needs uos.distance_matrix and uos.register_spheres (native/python/uos.pyi). Undo cannot be
exercised headless (``ed.undo`` polls False without a window); test_addon checks that both
are UNDO operators (Blender then stores the transforms Register to Active changes).
"""

import math
import sys
from types import SimpleNamespace

import bpy
import mathutils
import numpy as np
import pytest

from bl_helpers import ADDON, RecordingLayout, select_only

RESOLUTION = 16
BUDGET = 100


def scene_state():
    return (sorted(bpy.data.objects.keys()), sorted(bpy.data.meshes.keys()),
            {o.name: tuple(map(tuple, o.matrix_world)) for o in bpy.data.objects},
            "uos_shape_distances" in bpy.context.scene)


def add_mesh(kind, name, location=(0.0, 0.0, 0.0), **options):
    getattr(bpy.ops.mesh, f"primitive_{kind}_add")(location=location, **options)
    obj = bpy.context.active_object
    obj.name = name
    return obj


def select_in_turn(*objects):
    """Select ``objects`` one update at a time (recorded order); the last is active."""
    select_only()
    view_layer = bpy.context.view_layer
    view_layer.update()
    for obj in objects:
        obj.select_set(True)
        view_layer.update()
    view_layer.objects.active = objects[-1]


@pytest.fixture
def bunny(factory_scene, uos, bunny_path):
    """bunny00 as a mesh object (about 2 units long, at the origin)."""
    mesh_data = sys.modules[ADDON + ".mesh_data"]
    vertices, triangles = uos.read_mesh(bunny_path)
    vertices = np.asarray(vertices, dtype=np.float64)
    vertices = (vertices - vertices.mean(0)) * (2.0 / np.ptp(vertices, axis=0).max())
    return mesh_data.new_mesh_object("Bunny", vertices, triangles, factory_scene.collection)


# -- Shape Distance -----------------------------------------------------------------------


def test_shape_distance_metadata(addon):
    operator = bpy.types.Operator.bl_rna_get_subclass_py("OBJECT_OT_uos_shape_distance")
    assert operator.bl_idname == "object.uos_shape_distance"
    props = bpy.ops.object.uos_shape_distance.get_rna_type().properties
    assert props["sphere_budget"].default == 500 and props["alignment"].default == 'MOMENTS'


def test_distance_table(factory_scene, uos):
    cube = bpy.data.objects["Cube"]
    turned = add_mesh("cube", "Turned", location=(4.0, 0.0, 0.0), size=2.4,
                      rotation=(0.3, 0.5, 0.2))
    torus = add_mesh("torus", "Ring", location=(0.0, 4.0, 0.0), major_segments=32, minor_segments=12)
    select_in_turn(torus, cube, turned)
    assert bpy.ops.object.uos_shape_distance(resolution=RESOLUTION, sphere_budget=BUDGET) == {'FINISHED'}

    matching = sys.modules[ADDON + ".matching"]
    names, rows, weights, alignment = matching.distance_table(factory_scene)
    assert names == ["Ring", "Cube", "Turned"]  # selection order, the active last
    assert weights == [1.0, 1.0, 1.0] and alignment == 'MOMENTS'
    matrix = np.array(rows)
    assert matrix.shape == (3, 3)
    assert np.allclose(matrix, matrix.T) and np.all(np.diag(matrix) == 0.0)
    assert np.all(matrix[~np.eye(3, dtype=bool)] > 0.0)
    ring, box, box_turned = 0, 1, 2
    assert matrix[box, box_turned] < matrix[box, ring]
    assert matrix[box, box_turned] < matrix[box_turned, ring]

    ui = sys.modules[ADDON + ".ui"]
    layout = RecordingLayout()
    ui.VIEW3D_PT_uos_matching.draw(SimpleNamespace(layout=layout), bpy.context)
    pair_labels = [label for label in layout.labels if " - " in label]
    assert sorted(pair_labels) == ["Cube - Turned", "Ring - Cube", "Ring - Turned"]
    assert pair_labels[0] == "Cube - Turned"  # closest first
    assert f"{matrix[box, box_turned]:.4g}" in layout.labels


def test_shape_distance_errors(factory_scene):
    before = scene_state()
    select_only(bpy.data.objects["Cube"])
    with pytest.raises(RuntimeError, match=r"two or more selected objects \(only 'Cube' is selected\)"):
        bpy.ops.object.uos_shape_distance()
    select_only(bpy.data.objects["Camera"], bpy.data.objects["Cube"])
    with pytest.raises(RuntimeError, match="Cannot compare 'Camera': it is a camera"):
        bpy.ops.object.uos_shape_distance()
    assert scene_state() == before


# -- Register to Active -------------------------------------------------------------------


def rotation_error_degrees(matrix):
    """Angle of the rotation part of a (near-)rigid 4x4 matrix."""
    rotation = mathutils.Matrix([row[:3] for row in matrix[:3]]).to_quaternion()
    return math.degrees(rotation.angle if rotation.angle <= math.pi else 2 * math.pi - rotation.angle)


def test_register_metadata(addon):
    operator = bpy.types.Operator.bl_rna_get_subclass_py("OBJECT_OT_uos_register_to_active")
    assert operator.bl_idname == "object.uos_register_to_active"
    props = bpy.ops.object.uos_register_to_active.get_rna_type().properties
    assert {i.identifier for i in props["kind"].enum_items} == {'RIGID', 'SIMILARITY', 'AFFINE'}


def test_register_recovers_a_known_transform(bunny, uos):
    """A moved copy of the bunny (a mesh, converted on its own) is put back onto it."""
    copy = bunny.copy()
    copy.name = "Moved"
    bpy.context.scene.collection.objects.link(copy)
    axis = mathutils.Vector((1.0, 2.0, 0.5)).normalized()
    copy.matrix_world = (mathutils.Matrix.Translation((1.5, -0.7, 0.4))
                         @ mathutils.Matrix.Rotation(math.radians(35.0), 4, axis))
    bpy.context.view_layer.update()
    select_only(copy, bunny)
    assert bpy.ops.object.uos_register_to_active(kind='RIGID', resolution=32, sphere_budget=200) == {'FINISHED'}
    result = np.array(copy.matrix_world)  # should be the identity again
    assert abs(np.linalg.det(result[:3, :3]) - 1.0) < 1e-6
    # Two conversions of differently placed meshes do not give the same spheres: about 2 deg
    # and 2% off here (the library's tests hold the accuracy targets); a wrongly applied
    # matrix would be 35 deg and 1.7 units off.
    assert rotation_error_degrees(result.tolist()) < 4.0
    diagonal = float(np.linalg.norm(np.ptp(np.array([v.co for v in bunny.data.vertices]), axis=0)))
    assert np.linalg.norm(result[:3, 3]) < 0.04 * diagonal
    assert np.allclose(np.array(bunny.matrix_world), np.eye(4))  # the active object stays


@pytest.mark.parametrize("kind, scale", [('RIGID', 1.0), ('SIMILARITY', 1.2)])
def test_register_sphere_set_copy(bunny, uos, kind, scale):
    """A sphere set and a moved (and scaled) copy of it, the same spheres, register closely."""
    select_only(bunny)
    assert bpy.ops.object.uos_convert(resolution=24, simplify='COUNT', count=200) == {'FINISHED'}
    spheres = bpy.context.active_object
    copy = spheres.copy()
    copy.name = "Moved Spheres"
    bpy.context.scene.collection.objects.link(copy)
    copy.matrix_world = (mathutils.Matrix.Translation((0.3, 2.0, -1.0))
                         @ mathutils.Matrix.Rotation(math.radians(-50.0), 4, 'Z')
                         @ mathutils.Matrix.Scale(scale, 4))
    bpy.context.view_layer.update()
    select_only(copy, spheres)
    assert bpy.ops.object.uos_register_to_active(kind=kind) == {'FINISHED'}
    result = np.array(copy.matrix_world)
    assert abs(np.linalg.det(result[:3, :3]) ** (1.0 / 3.0) - 1.0) < 0.01
    assert rotation_error_degrees(result.tolist()) < 1.0
    assert np.linalg.norm(result[:3, 3]) < 0.01


def test_register_errors(factory_scene):
    cube, camera = bpy.data.objects["Cube"], bpy.data.objects["Camera"]
    before = scene_state()
    select_only(cube)
    with pytest.raises(RuntimeError, match="one or more other selected objects"):
        bpy.ops.object.uos_register_to_active()
    select_only(camera, cube)
    with pytest.raises(RuntimeError, match="Cannot register 'Camera': it is a camera"):
        bpy.ops.object.uos_register_to_active()
    assert scene_state() == before


def test_register_matches_by_position_by_default():
    """Registration is position-led (ws = wf = 0) while the other matching operators weigh all three."""
    register = bpy.ops.object.uos_register_to_active.get_rna_type().properties
    morph = bpy.ops.object.uos_morph.get_rna_type().properties
    assert (register["weight_position"].default, register["weight_size"].default,
            register["weight_feature"].default) == (1.0, 0.0, 0.0)
    assert (morph["weight_size"].default, morph["weight_feature"].default) == (1.0, 1.0)
    assert register["trim"].default == 0.5
