"""File > Export > Sphere Sets: converted objects (one parented to another, moved, rotated,
scaled) written as URDF, cuRobo YAML, MJCF and JSON; the files' spheres, taken back through
the link frames, are the objects' world spheres. Also the Budget of the Convert redo panel
and the fit's cover figures in the sidebar.
"""

import json
import math
import re
import sys
import xml.etree.ElementTree as ET

import bpy
import numpy as np
import pytest
from mathutils import Euler, Matrix, Quaternion

from bl_helpers import ADDON, RecordingLayout, select_only, spheres_of

TOLERANCE = 1e-5  # the objects store float32


@pytest.fixture
def scene_objects(factory_scene, uos):
    """Three sphere sets: 'Body' (moved and rotated), 'Arm' (a child of Body, moved, rotated
    and scaled by 1.5) and 'Loose' (no parent); Body is active."""
    bpy.ops.mesh.primitive_ico_sphere_add(radius=0.6, location=(3.0, 0.0, 0.0))
    select_only(bpy.data.objects["Cube"], bpy.data.objects["Icosphere"])
    assert bpy.ops.object.uos_convert(resolution=12) == {'FINISHED'}
    body, arm = bpy.data.objects["Cube UoS"], bpy.data.objects["Icosphere UoS"]
    body.name, arm.name = "Body", "Arm"
    loose = body.copy()  # shares the mesh and the sphere-set properties
    loose.name = "Loose"
    bpy.context.scene.collection.objects.link(loose)
    body.matrix_world = Matrix.Translation((1.0, -2.0, 0.5)) @ Euler((0.3, -0.4, 1.1)).to_matrix().to_4x4()
    arm.parent = body
    arm.matrix_world = (Matrix.Translation((0.5, 0.25, 2.0)) @ Euler((-0.7, 0.2, 0.4)).to_matrix().to_4x4()
                        @ Matrix.Scale(1.5, 4))
    loose.matrix_world = Matrix.Translation((0.0, 5.0, 0.0)) @ Euler((0.0, 0.0, 2.0)).to_matrix().to_4x4()
    bpy.context.view_layer.update()
    select_only(loose, arm, body)
    return body, arm, loose


def world_spheres(obj):
    centres, radii = spheres_of(obj)
    scale = obj.matrix_world.to_scale()[0]
    return centres, radii * scale


def unscaled(obj):
    m = np.array([list(row) for row in obj.matrix_world])
    m[:3, :3] /= np.linalg.norm(m[:3, 0])
    return m


def transform(matrix, centres):
    centres = np.asarray(centres, dtype=float).reshape(-1, 3)
    return centres @ matrix[:3, :3].T + matrix[:3, 3]


def floats(text):
    return [float(v) for v in text.split()]


def rotation(axis, angle):
    return np.array(Matrix.Rotation(angle, 3, axis))


def expect_world(objects, frames, spheres):
    """Each object's world spheres are its link's spheres through the link's world frame."""
    for obj in objects:
        centres, radii = world_spheres(obj)
        got_centres, got_radii = spheres[obj.name]
        assert np.allclose(transform(frames[obj.name], got_centres), centres, atol=TOLERANCE), obj.name
        assert np.allclose(got_radii, radii, rtol=TOLERANCE), obj.name


def export(path, **options):
    assert bpy.ops.export_scene.uos_sphere_sets(filepath=str(path), **options) == {'FINISHED'}


def test_menu_entry_and_operator(addon):
    export_spheres = sys.modules[ADDON + ".export_spheres"]
    assert export_spheres.draw_export_menu in bpy.types.TOPBAR_MT_file_export.draw._draw_funcs

    class FakeMenu:
        layout = RecordingLayout()

    export_spheres.draw_export_menu(FakeMenu, bpy.context)
    assert FakeMenu.layout.operators == ["export_scene.uos_sphere_sets"]
    props = bpy.ops.export_scene.uos_sphere_sets.get_rna_type().properties
    assert {item.identifier for item in props["file_format"].enum_items} == {'URDF', 'CUROBO', 'MJCF', 'JSON'}
    assert set(props["filter_glob"].default.split(";")) >= {"*.urdf", "*.yaml", "*.yml", "*.json", "*.xml"}


def test_json(scene_objects, tmp_path):
    body, arm, loose = scene_objects
    path = tmp_path / "set.json"
    export(path)
    links = json.loads(path.read_text())["links"]
    assert [link["name"] for link in links] == ["Body", "Arm", "Loose"]  # active root first
    by_name = {link["name"]: link for link in links}
    assert by_name["Arm"]["parent"] == "Body" and by_name["Body"]["parent"] is None
    assert by_name["Loose"]["parent"] is None
    frames = {}
    for link in links:
        origin = np.array(link["origin"])
        frames[link["name"]] = (frames[link["parent"]] @ origin) if link["parent"] else origin
    assert np.allclose(frames["Body"], unscaled(body), atol=1e-6)
    spheres = {link["name"]: ([s["center"] for s in link["spheres"]], [s["radius"] for s in link["spheres"]])
               for link in links}
    expect_world(scene_objects, frames, spheres)


def read_curobo_yaml(text):
    """{link: (centres, radii)} of the YAML uos writes (no PyYAML in some Blender Pythons)."""
    lines = [line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    assert lines[0] == "collision_spheres:"
    spheres, link = {}, None
    for line in lines[1:]:
        if m := re.fullmatch(r"  \"?([^\"]+)\"?:", line):
            link = m.group(1)
            spheres[link] = ([], [])
        elif m := re.fullmatch(r"    - center: \[([^\]]+)\]", line):
            spheres[link][0].append([float(v) for v in m.group(1).split(",")])
        elif m := re.fullmatch(r"      radius: (\S+)", line):
            spheres[link][1].append(float(m.group(1)))
        else:
            raise AssertionError(f"unexpected line {line!r}")
    return spheres


def test_curobo_yaml(scene_objects, tmp_path):
    path = tmp_path / "set.yml"
    export(path)
    spheres = read_curobo_yaml(path.read_text())
    assert set(spheres) == {"Body", "Arm", "Loose"}
    # cuRobo's spheres are in the link frames: the objects' unscaled world frames.
    expect_world(scene_objects, {obj.name: unscaled(obj) for obj in scene_objects}, spheres)


def test_urdf(scene_objects, tmp_path):
    body, arm, loose = scene_objects
    path = tmp_path / "set.urdf"
    export(path, robot_name="my_robot")
    robot = ET.parse(path).getroot()
    assert robot.tag == "robot" and robot.get("name") == "my_robot"
    joints = {j.find("child").get("link"): j for j in robot.findall("joint")}
    assert {child: j.find("parent").get("link") for child, j in joints.items()} == {"Arm": "Body", "Loose": "Body"}
    frames = {"Body": unscaled(body)}  # the URDF's frame is its root's
    for child in ("Arm", "Loose"):
        origin = joints[child].find("origin")
        roll, pitch, yaw = floats(origin.get("rpy"))
        local = np.eye(4)
        local[:3, :3] = rotation('Z', yaw) @ rotation('Y', pitch) @ rotation('X', roll)
        local[:3, 3] = floats(origin.get("xyz"))
        frames[child] = frames["Body"] @ local
        assert joints[child].get("type") == "fixed"
    spheres = {}
    for link in robot.findall("link"):
        collisions = link.findall("collision")
        spheres[link.get("name")] = ([floats(c.find("origin").get("xyz")) for c in collisions],
                                     [float(c.find("geometry/sphere").get("radius")) for c in collisions])
    expect_world(scene_objects, frames, spheres)


def test_mjcf(scene_objects, tmp_path):
    path = tmp_path / "set.xml"
    export(path)
    root = ET.parse(path).getroot()
    assert root.tag == "mujoco"
    frames, spheres = {}, {}

    def walk(element, at):
        for body in element.findall("body"):
            local = np.eye(4)
            local[:3, :3] = np.array(Quaternion(floats(body.get("quat"))).to_matrix())  # w x y z
            local[:3, 3] = floats(body.get("pos"))
            name = body.get("name")
            frames[name] = at @ local
            geoms = body.findall("geom")
            spheres[name] = ([floats(g.get("pos")) for g in geoms], [float(g.get("size")) for g in geoms])
            walk(body, frames[name])

    walk(root.find("worldbody"), np.eye(4))
    assert set(frames) == {"Body", "Arm", "Loose"}
    assert root.find("worldbody/body[@name='Body']/body[@name='Arm']") is not None
    expect_world(scene_objects, frames, spheres)


def test_source_urdf_keeps_its_visuals(scene_objects, tmp_path):
    source = tmp_path / "robot.urdf"
    source.write_text('<robot name="r"><link name="Body"><visual><geometry><box size="1 1 1"/></geometry>'
                      '</visual><collision><geometry><box size="1 1 1"/></geometry></collision></link>'
                      '<link name="Arm"/><link name="Loose"/>'
                      '<joint name="j" type="fixed"><parent link="Body"/><child link="Arm"/></joint>'
                      '<joint name="k" type="fixed"><parent link="Body"/><child link="Loose"/></joint></robot>')
    path = tmp_path / "out.urdf"
    export(path, source_urdf=str(source))
    robot = ET.parse(path).getroot()
    body = robot.find("link[@name='Body']")
    assert body.find("visual/geometry/box") is not None
    assert len(body.findall("collision")) == len(scene_objects[0].data.vertices)
    assert all(c.find("geometry/sphere") is not None for c in body.findall("collision"))
    assert [j.get("name") for j in robot.findall("joint")] == ["j", "k"]


def test_nothing_selected_writes_nothing(scene_objects, tmp_path):
    path = tmp_path / "none.json"
    select_only()
    with pytest.raises(RuntimeError, match="Select at least one sphere-set object"):
        bpy.ops.export_scene.uos_sphere_sets(filepath=str(path))
    select_only(bpy.data.objects["Cube"])  # a mesh, not a sphere set
    with pytest.raises(RuntimeError, match="Select at least one sphere-set object"):
        bpy.ops.export_scene.uos_sphere_sets(filepath=str(path))
    assert not path.exists()


def test_non_uniform_scale_is_refused(scene_objects, tmp_path):
    body, arm, loose = scene_objects
    loose.scale = (1.0, 2.0, 1.0)
    bpy.context.view_layer.update()
    path = tmp_path / "bad.urdf"
    with pytest.raises(RuntimeError, match="'Loose' is scaled non-uniformly"):
        bpy.ops.export_scene.uos_sphere_sets(filepath=str(path))
    assert not path.exists()


def test_unknown_extension_gets_the_formats(scene_objects, tmp_path):
    export(tmp_path / "set", file_format='JSON')
    assert json.loads((tmp_path / "set.json").read_text())["links"]


class TextRecordingLayout(RecordingLayout):
    """RecordingLayout that also keeps the text each property is drawn with."""

    def __init__(self):
        super().__init__()
        self.texts = {}

    def prop(self, data, name, **kwargs):
        super().prop(data, name, **kwargs)
        self.texts[name] = kwargs.get("text")


def test_fit_count_reads_as_budget_and_is_stored(factory_scene, uos):
    reduce = sys.modules[ADDON + ".reduce"]
    layout = TextRecordingLayout()
    reduce.ReductionProperties.draw_reduction(None, layout, 'FIT_CONSERVATIVE')
    assert layout.texts["count"] == "Budget"
    layout = TextRecordingLayout()
    reduce.ReductionProperties.draw_reduction(None, layout, 'COUNT')
    assert layout.texts["count"] is None
    props = bpy.ops.object.uos_convert.get_rna_type().properties
    assert "exact number of spheres" in props["count"].description

    select_only(bpy.data.objects["Cube"])
    assert bpy.ops.object.uos_convert(resolution=12, simplify='FIT_CONSERVATIVE', count=12) == {'FINISHED'}
    obj = bpy.context.active_object
    assert len(obj.data.vertices) == 12 and obj["uos_budget"] == 12
    assert obj["uos_diagonal"] == pytest.approx(2.0 * math.sqrt(3.0), rel=1e-6)
    if hasattr(uos.SimplifyResult, "worst_gap"):
        assert obj["uos_worst_gap"] >= 0.0 and obj["uos_worst_protrusion"] >= 0.0
        assert isinstance(obj["uos_cover_certified"], (bool, int))


def test_sidebar_shows_the_cover_figures(factory_scene, uos):
    select_only(bpy.data.objects["Cube"])
    assert bpy.ops.object.uos_convert(resolution=12, simplify='FIT', count=10) == {'FINISHED'}
    obj = bpy.context.active_object
    obj["uos_worst_gap"] = 0.01
    obj["uos_worst_protrusion"] = 0.02
    obj["uos_diagonal"] = 2.0
    obj["uos_cover_certified"] = True

    class FakePanel:
        layout = RecordingLayout()

    bpy.types.VIEW3D_PT_uos.draw(FakePanel, bpy.context)
    labels = FakePanel.layout.labels
    assert "Worst gap: 0.01 (0.5% of diagonal)" in labels
    assert "Worst protrusion: 0.02 (1% of diagonal)" in labels
    assert "Cover: certified" in labels
