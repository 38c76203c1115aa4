"""Registration, UI hooks, the display node group and the native-module error path."""

import sys
from types import SimpleNamespace

import bpy
import pytest

from bl_helpers import ADDON, RecordingLayout, select_only


def test_enabled_through_addon_utils(addon):
    import addon_utils

    assert addon_utils.check(ADDON) == (True, True)
    assert ADDON in bpy.context.preferences.addons
    assert addon.bl_info["blender"] == (3, 4, 0)
    assert addon.bl_info["category"] == "Object"
    for name in ("OBJECT_OT_uos_mesh_from_spheres", "OBJECT_OT_uos_sphere_set_to_metaballs", "OBJECT_OT_uos_morph", "OBJECT_OT_uos_shape_distance",
                 "OBJECT_OT_uos_register_to_active", "VIEW3D_PT_uos_matching"):
        assert hasattr(bpy.types, name), name
    assert hasattr(bpy.types.Object, "uos_display")


def test_every_class_is_registered_and_every_scene_changing_operator_undoable(addon):
    """Blender pushes an undo step after an operator with UNDO in bl_options finishes (the
    windowed suite undoes Convert, Simplify and Morph for real); the exporter writes files
    only, so it has nothing to undo and must not push a step."""
    operators = [c for c in addon._CLASSES if issubclass(c, bpy.types.Operator)]
    assert len(operators) >= 9
    for cls in addon._CLASSES:
        assert cls.is_registered, cls.__name__
    for cls in operators:
        assert "REGISTER" in cls.bl_options, cls.bl_idname
        writes_files_only = cls.bl_idname.startswith("export_scene.")
        assert ("UNDO" in cls.bl_options) != writes_files_only, cls.bl_idname


def test_operator_metadata(addon):
    op = bpy.types.OBJECT_OT_uos_convert
    assert op.bl_idname == "object.uos_convert"
    assert op.bl_label == "Convert to Union of Spheres"
    props = bpy.ops.object.uos_convert.get_rna_type().properties
    assert props["source"].default == 'AUTO'
    assert {item.identifier for item in props["source"].enum_items} == {
        'AUTO', 'VOLUME', 'WINDING', 'VERTICES', 'RAYCAST', 'POINTS', 'POINTS_WINDING'}
    assert props["size_mode"].default == 'RESOLUTION'
    assert props["resolution"].default == 128
    assert (props["resolution"].hard_min, props["resolution"].hard_max) == (8, 1024)
    assert props["min_radius"].default == 0.0
    assert props["grid_name"].default == ""
    assert props["use_default_threshold"].default is True


def test_menu_entry_and_panel(addon):
    ui = sys.modules[ADDON + ".ui"]
    assert ui.draw_object_menu in bpy.types.VIEW3D_MT_object.draw._draw_funcs
    panel = bpy.types.VIEW3D_PT_uos
    assert panel.bl_category == "Union of Spheres"
    assert panel.bl_region_type == 'UI'
    assert bpy.types.VIEW3D_PT_uos_matching.bl_parent_id == "VIEW3D_PT_uos"
    menu = RecordingLayout()
    ui.draw_object_menu(SimpleNamespace(layout=menu), bpy.context)
    assert menu.operators == ["object.uos_convert", "object.uos_simplify", "object.uos_mesh_from_spheres",
                              "object.uos_sphere_set_to_metaballs",
                              "object.uos_morph",
                              "object.uos_shape_distance", "object.uos_register_to_active"]


def test_manifest_matches_bl_info(addon):
    import os
    import tomllib

    path = os.path.join(os.path.dirname(addon.__file__), "blender_manifest.toml")
    with open(path, "rb") as handle:
        manifest = tomllib.load(handle)
    assert manifest["schema_version"] == "1.0.0"
    assert manifest["id"] == ADDON
    assert manifest["type"] == "add-on"
    assert manifest["blender_version_min"] == "4.2.0"
    assert manifest["license"] == ["SPDX:GPL-3.0-or-later"]
    assert manifest["name"] == addon.bl_info["name"]
    assert manifest["version"] == ".".join(map(str, addon.bl_info["version"]))


def test_poll_needs_mesh_or_volume(factory_scene):
    select_only()
    assert not bpy.ops.object.uos_convert.poll()
    select_only(bpy.data.objects["Camera"])
    assert not bpy.ops.object.uos_convert.poll()
    with pytest.raises(RuntimeError):
        bpy.ops.object.uos_convert()
    select_only(bpy.data.objects["Camera"], bpy.data.objects["Cube"])
    assert bpy.ops.object.uos_convert.poll()


def test_node_group_is_created_once(factory_scene, addon):
    display = sys.modules[ADDON + ".display_nodes"]
    group = display.ensure_node_group()
    assert group.name == "UoS Spheres" and group.bl_idname == "GeometryNodeTree"
    assert display.ensure_node_group() == group
    assert [g.name for g in bpy.data.node_groups].count("UoS Spheres") == 1
    kinds = {node.bl_idname for node in group.nodes}
    assert {"GeometryNodeMeshToPoints", "GeometryNodeInstanceOnPoints", "GeometryNodeMeshIcoSphere",
            "GeometryNodeIsViewport", "GeometryNodeSwitch", "GeometryNodeSetMaterial",
            "GeometryNodeInputNamedAttribute", "GeometryNodePointsToVolume", "GeometryNodeVolumeToMesh"} <= kinds
    names = [n for n in group.nodes if n.bl_idname == "GeometryNodeInputNamedAttribute"]
    assert names[0].inputs["Name"].default_value == "radius"
    materials = [n.inputs["Material"].default_value for n in group.nodes
                 if n.bl_idname == "GeometryNodeSetMaterial"]
    assert len(materials) == 3 and all(m and m.name == "UoS Material" for m in materials)
    assert any(n.type == 'BSDF_PRINCIPLED' for n in materials[0].node_tree.nodes)
    # Every link is valid (no link into an unavailable socket of the 3.x Switch).
    assert all(link.is_valid and not link.to_socket.is_unavailable
               and not link.from_socket.is_unavailable for link in group.links)
    switches = [n for n in group.nodes if n.bl_idname == "GeometryNodeSwitch"]
    assert len(switches) == 2  # viewport / render, then spheres / smooth surface
    for switch in switches:
        assert switch.input_type == 'GEOMETRY'
        linked = {s.name for s in switch.inputs if s.is_linked}
        assert linked == {"Switch", "False", "True"}


def test_missing_native_module_is_a_clear_error(factory_scene, addon, monkeypatch):
    native = sys.modules[ADDON + ".native"]
    monkeypatch.setattr(native, "LIB_DIR", "/nonexistent")
    monkeypatch.setitem(sys.modules, "uos", None)  # makes "import uos" fail
    native.forget()
    try:
        select_only(bpy.data.objects["Cube"])
        before = set(bpy.data.objects.keys())
        with pytest.raises(RuntimeError, match="native module uos not found: build it with"):
            bpy.ops.object.uos_convert()
        assert set(bpy.data.objects.keys()) == before
        assert not native.available()
    finally:
        native.forget()


class FakeWindowManager:
    """Records what the operator's progress sends to the window manager."""

    def __init__(self):
        self.values = []

    def progress_update(self, value):
        self.values.append(value)


def test_progress_feeds_window_manager(addon):

    wm = FakeWindowManager()
    progress = sys.modules[ADDON + ".jobs"]._Progress(wm, 2)
    progress.start(1)  # second of two objects: [0.5, 1] of the bar
    convert, simplify = progress.part(0.0, 0.5), progress.part(0.5, 1.0)  # two uos calls
    assert convert("delaunay", 0.5) is True
    assert convert("circumspheres", 1.0) is True
    assert simplify("cluster", 0.0) is True
    assert simplify.part(0.5, 1.0)("redundant", 1.0) is True
    assert convert("delaunay", 0.1) is True  # a late report of an earlier part
    assert progress.stage == "delaunay"
    assert wm.values == pytest.approx([0.625, 0.75, 0.75, 1.0, 1.0])
    assert wm.values == sorted(wm.values)  # never moves back


def test_progress_is_fed_by_uos(factory_scene, uos, addon):
    """The real callback is called (on the calling thread) and reaches 1."""
    mesh_data = sys.modules[ADDON + ".mesh_data"]
    cube = bpy.data.objects["Cube"]
    vertices, triangles = mesh_data.evaluated_world_triangles(cube, bpy.context.evaluated_depsgraph_get())

    wm = FakeWindowManager()
    progress = sys.modules[ADDON + ".jobs"]._Progress(wm, 1)
    uos.convert_mesh(vertices, triangles, resolution=16, progress=progress)
    assert len(wm.values) > 2
    assert wm.values == sorted(wm.values)
    assert wm.values[-1] == pytest.approx(1.0)


def test_radius_scale_helper(addon):
    from mathutils import Matrix

    mesh_data = sys.modules[ADDON + ".mesh_data"]
    factor, uniform = mesh_data.radius_scale(Matrix.Diagonal((2.0, 2.0, 2.0, 1.0)))
    assert factor == pytest.approx(2.0) and uniform
    factor, uniform = mesh_data.radius_scale(Matrix.Diagonal((1.0, 8.0, 1.0, 1.0)))
    assert factor == pytest.approx(2.0) and not uniform
    rotation = Matrix.Rotation(0.7, 4, 'Z') @ Matrix.Diagonal((3.0, 3.0, 3.0, 1.0))
    factor, uniform = mesh_data.radius_scale(rotation)
    assert factor == pytest.approx(3.0) and uniform


def test_panel_shows_sphere_set_facts(factory_scene, uos):
    select_only(bpy.data.objects["Cube"])
    assert bpy.ops.object.uos_convert(resolution=16) == {'FINISHED'}
    obj = bpy.context.active_object
    assert obj.name == "Cube UoS"

    class FakePanel:
        layout = RecordingLayout()

    bpy.types.VIEW3D_PT_uos.draw(FakePanel, bpy.context)
    labels = FakePanel.layout.labels
    assert FakePanel.layout.operators == ["object.uos_convert", "object.uos_simplify", "object.uos_measure"]
    assert f"Spheres: {len(obj.data.vertices)}" in labels
    assert f"Boundary points: {obj['uos_boundary_points']}" in labels
    assert "Source: Cube" in labels
    assert any(text.startswith("Voxel size: 0.125") for text in labels)
    assert any(text.startswith("Radius: ") for text in labels)
    assert not any("not found" in text for text in labels)
