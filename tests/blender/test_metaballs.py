"""Sphere Set to Metaballs: lone elements at their spheres, blending, the element limit, morphs."""

import bpy
import numpy as np
import pytest

from bl_helpers import select_only


def _sphere_set(name, centers, radii):
    from union_of_spheres import mesh_data
    obj = mesh_data.new_sphere_set_object(name, np.asarray(centers, float), np.asarray(radii, float),
                                          bpy.context.scene.collection)
    obj["uos_sphere_count"] = len(radii)
    return obj


def _evaluated_vertices(obj):
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    try:
        return np.array([v.co[:] for v in mesh.vertices])
    finally:
        obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh_clear()


def _morph(name_a, name_b):
    """A morph over frames 1-11 between two small sphere sets named ``name_a`` and ``name_b``."""
    a = _sphere_set(name_a, [[0, 0, 0], [0.8, 0, 0]], [0.4, 0.3])
    b = _sphere_set(name_b, [[0, 2, 0], [0.5, 2.5, 0]], [0.3, 0.35])
    select_only(a, b)
    assert bpy.ops.object.uos_morph(order=f"{name_a};{name_b}", frame_start=1, frame_length=10) == {'FINISHED'}
    return bpy.context.active_object


def test_lone_element_surface_is_its_sphere():
    obj = _sphere_set("MbLone", [[1.0, 0.0, 0.0]], [0.5])
    select_only(obj)
    assert bpy.ops.object.uos_sphere_set_to_metaballs(blend=0.1) == {'FINISHED'}
    made = bpy.context.active_object
    assert made.type == 'META' and len(made.data.elements) == 1
    made.data.resolution = 0.02
    v = _evaluated_vertices(made)
    assert np.abs(np.linalg.norm(v - [1, 0, 0], axis=1) - 0.5).max() < 0.01


def test_close_spheres_blend_far_ones_do_not():
    from union_of_spheres.metaballs import element_parameters
    influence, stiffness = element_parameters(np.array([0.5, 1.0]), 0.2)
    assert np.allclose(influence, [0.7, 1.2]) and (stiffness <= 10).all()
    # 0.1 apart: one blob with blend 0.3 (it bridges the gap), none between with blend 0.02.
    for blend, bridged in ((0.3, True), (0.02, False)):
        obj = _sphere_set(f"MbPair{blend}", [[0, 0, 0], [1.1, 0, 0]], [0.5, 0.5])
        select_only(obj)
        assert bpy.ops.object.uos_sphere_set_to_metaballs(blend=blend) == {'FINISHED'}
        made = bpy.context.active_object
        made.data.resolution = 0.02
        v = _evaluated_vertices(made)
        near_gap = np.abs(v[:, 0] - 0.55) < 0.02
        assert bool(near_gap.any()) == bridged


def test_above_the_element_limit_it_asks_to_simplify():
    from union_of_spheres.metaballs import ELEMENT_LIMIT
    rng = np.random.default_rng(0)
    n = ELEMENT_LIMIT + 10
    obj = _sphere_set("MbMany", rng.uniform(-1, 1, size=(n, 3)), np.full(n, 0.05))
    select_only(obj)
    before = set(bpy.data.objects.keys())
    with pytest.raises(RuntimeError, match="Simplify First"):
        bpy.ops.object.uos_sphere_set_to_metaballs()
    assert set(bpy.data.objects.keys()) == before
    assert bpy.ops.object.uos_sphere_set_to_metaballs(simplify_first=True) == {'FINISHED'}
    assert len(bpy.context.active_object.data.elements) <= ELEMENT_LIMIT


def test_morph_metaballs_are_keyframed_from_first_to_last_key():
    select_only(_morph("MbA", "MbB"))
    assert bpy.ops.object.uos_sphere_set_to_metaballs(blend=0.05) == {'FINISHED'}
    made = bpy.context.active_object
    scene = bpy.context.scene
    from union_of_spheres.metaballs import element_parameters
    for frame, key in ((1, "MbA"), (11, "MbB")):
        scene.frame_set(frame)
        co = np.array([e.co[:] for e in made.data.elements])
        radius = np.array([e.radius for e in made.data.elements])
        src = np.array([v.co[:] for v in bpy.data.objects[key].data.vertices])
        src_r = np.array([d.value for d in bpy.data.objects[key].data.attributes["radius"].data])
        # every element sits on a sphere of the key, with that sphere's radius of influence
        for c, rr in zip(co, radius):
            k = np.argmin(np.linalg.norm(src - c, axis=1))
            assert np.linalg.norm(src[k] - c) < 1e-4
            assert rr == pytest.approx(element_parameters(src_r[k:k + 1], 0.05)[0][0], rel=1e-4)


def _datablocks():
    return (set(bpy.data.objects.keys()), set(bpy.data.metaballs.keys()), set(bpy.data.actions.keys()))


def test_a_failure_on_any_object_leaves_the_scene_as_it_was(monkeypatch):
    """All or nothing: when the second of two objects fails, the first one's metaballs are
    removed too, and a failure after keyframing (a morph) leaves no object, metaball data
    or action behind."""
    from union_of_spheres import metaballs
    first = _sphere_set("MbFirst", [[0, 0, 0]], [0.5])
    second = _sphere_set("MbSecond", [[3, 0, 0]], [0.5])
    real = metaballs.element_parameters
    calls = []

    def fail_second(radii, blend):
        calls.append(1)
        if len(calls) == 2:
            raise RuntimeError("planted failure")
        return real(radii, blend)

    monkeypatch.setattr(metaballs, "element_parameters", fail_second)
    select_only(first, second)
    before = _datablocks()
    with pytest.raises(RuntimeError, match="planted failure"):
        bpy.ops.object.uos_sphere_set_to_metaballs(blend=0.1)
    assert len(calls) == 2
    assert _datablocks() == before
    monkeypatch.setattr(metaballs, "element_parameters", real)

    select_only(_morph("MbKeyA", "MbKeyB"))
    before = _datablocks()

    def no_collection(context, source):
        raise RuntimeError("planted link failure")

    monkeypatch.setattr(metaballs, "target_collection", no_collection)
    with pytest.raises(RuntimeError, match="planted link failure"):
        bpy.ops.object.uos_sphere_set_to_metaballs(blend=0.05)
    assert _datablocks() == before
