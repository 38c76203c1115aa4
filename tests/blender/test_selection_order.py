"""Selection order: recorded by a depsgraph_update_post handler, which also runs headless."""

import sys

import bpy
import pytest

from bl_helpers import ADDON


@pytest.fixture
def order(addon):
    return sys.modules[ADDON + ".selection_order"]


def make(scene, *names):
    objects = []
    for name in names:
        obj = bpy.data.objects.new(name, None)
        scene.collection.objects.link(obj)
        objects.append(obj)
    return objects


def deselect_all(view_layer):
    for obj in view_layer.objects:
        obj.select_set(False)
    view_layer.objects.active = None
    view_layer.update()


def select_in_turn(view_layer, *objects):
    """Select one object per depsgraph update, as clicks in the viewport do."""
    for obj in objects:
        obj.select_set(True)
        view_layer.update()


def names(objects):
    return [obj.name for obj in objects]


def test_handler_is_registered(order):
    assert order._on_depsgraph_update in bpy.app.handlers.depsgraph_update_post
    assert order._on_load in bpy.app.handlers.load_post


def test_order_of_selection_with_active_last(factory_scene, order):
    view_layer = bpy.context.view_layer
    c, a, b = make(factory_scene, "C", "A", "B")
    deselect_all(view_layer)
    select_in_turn(view_layer, c, a, b)
    assert order.recorded(factory_scene, view_layer) == ["C", "A", "B"]
    assert names(order.ordered_selection(bpy.context)) == ["C", "A", "B"]
    view_layer.objects.active = a
    assert names(order.ordered_selection(bpy.context)) == ["C", "B", "A"]


def test_deselected_objects_are_forgotten(factory_scene, order):
    view_layer = bpy.context.view_layer
    a, b, c = make(factory_scene, "A", "B", "C")
    deselect_all(view_layer)
    select_in_turn(view_layer, c, b, a)
    b.select_set(False)
    view_layer.update()
    select_in_turn(view_layer, b)
    assert names(order.ordered_selection(bpy.context)) == ["C", "A", "B"]


def test_unknown_order_comes_first_by_name(factory_scene, order):
    view_layer = bpy.context.view_layer
    a, b, c, d = make(factory_scene, "A", "B", "C", "D")
    deselect_all(view_layer)
    select_in_turn(view_layer, d)
    for obj in (c, a):  # selected in one update: their order is unknown (by name)
        obj.select_set(True)
    view_layer.update()
    assert order.recorded(factory_scene, view_layer) == ["D", "A", "C"]
    b.select_set(True)  # no update yet: not recorded at all
    assert names(order.ordered_selection(bpy.context)) == ["B", "D", "A", "C"]


def test_record_is_per_view_layer_and_cleared_on_load(factory_scene, order):
    view_layer = bpy.context.view_layer
    a, b = make(factory_scene, "A", "B")
    deselect_all(view_layer)
    select_in_turn(view_layer, b, a)
    other = factory_scene.view_layers.new("Other")
    assert order.recorded(factory_scene, other) == []
    assert order.recorded(factory_scene, view_layer) == ["B", "A"]
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    scene, view_layer = bpy.context.scene, bpy.context.view_layer
    assert (scene.name, view_layer.name) == ("Scene", "ViewLayer")
    assert "A" not in order.recorded(scene, view_layer)


def test_objects_from_names(factory_scene, order):
    a, b = make(factory_scene, "A", "B")
    assert order.objects_from_names(" A ; ;B") == [a, b]  # blanks and empty parts are ignored
    with pytest.raises(KeyError, match="Nope"):
        order.objects_from_names("A;Nope")
