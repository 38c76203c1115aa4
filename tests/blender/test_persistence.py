"""A saved sphere set opens intact without the add-on."""

import addon_utils
import bpy
import pytest

from bl_helpers import ADDON, addon_enabled, select_only, spheres_of


def test_reopen_without_addon(factory_scene, uos, tmp_path):
    select_only(bpy.data.objects["Cube"])
    assert bpy.ops.object.uos_convert(resolution=32) == {'FINISHED'}
    obj = bpy.data.objects["Cube UoS"]
    count = len(obj.data.vertices)
    radii_before = spheres_of(obj)[1]
    path = str(tmp_path / "spheres.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)

    addon_utils.disable(ADDON, default_set=True)
    try:
        assert not addon_enabled()
        assert not hasattr(bpy.types, "OBJECT_OT_uos_convert")
        bpy.ops.wm.open_mainfile(filepath=path)

        obj = bpy.data.objects["Cube UoS"]
        assert len(obj.data.vertices) == count
        attribute = obj.data.attributes.get("radius")
        assert attribute is not None and (attribute.domain, attribute.data_type) == ('POINT', 'FLOAT')
        assert spheres_of(obj)[1] == pytest.approx(radii_before)
        modifier = obj.modifiers["UoS Display"]
        assert modifier.type == 'NODES' and modifier.node_group.name == "UoS Spheres"
        assert obj["uos_source"] == bpy.data.objects["Cube"]
        assert obj["uos_sphere_count"] == count
        # The display still works: one viewport instance per sphere.
        depsgraph = bpy.context.evaluated_depsgraph_get()
        instances = sum(1 for inst in depsgraph.object_instances
                        if inst.is_instance and inst.parent and inst.parent.original == obj)
        assert instances == count
    finally:
        addon_utils.enable(ADDON, default_set=True)
    assert addon_enabled()
