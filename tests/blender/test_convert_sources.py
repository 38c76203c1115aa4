"""The Source choice of Convert for meshes and point clouds: Automatic (the library's choice:
level set for closed meshes, winding number for open ones; points for meshes without faces),
Ray Casting and Point Cloud, with the Views / Verification / Shell Thickness options
(test_convert_routes.py: Winding Number, and Automatic against the CLI and the module)."""

import sys

import bmesh
import bpy
import numpy as np
import pytest

from bl_helpers import ADDON, select_only, sphere_objects, spheres_of

RESOLUTION = 32  # rays along the longest side: spacing 2 / 32 for the 2 x 2 x 2 cube


def convert(**options):
    assert bpy.ops.object.uos_convert(**options) == {'FINISHED'}
    return bpy.context.active_object


def surface_gap(points, centres, radii):
    """Per point, min over spheres of | |p - c| - r | (distance to the nearest sphere surface)."""
    gaps = np.empty(len(points))
    for start in range(0, len(points), 256):
        chunk = points[start:start + 256]
        distances = np.linalg.norm(chunk[:, None, :] - centres[None, :, :], axis=2)
        gaps[start:start + 256] = np.abs(distances - radii[None, :]).min(axis=1)
    return gaps


def open_cube():
    """The factory cube with its top (+Z) face deleted."""
    cube = bpy.data.objects["Cube"]
    bm = bmesh.new()
    bm.from_mesh(cube.data)
    top = [face for face in bm.faces if face.normal.z > 0.5]
    assert len(top) == 1
    bmesh.ops.delete(bm, geom=top, context='FACES_ONLY')
    bm.to_mesh(cube.data)
    bm.free()
    cube.data.update()
    return cube


def uv_sphere(name, radius=1.0):
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=32, v_segments=16, **{
        "radius" if bpy.app.version >= (3, 0, 0) else "diameter": radius})
    bm.to_mesh(mesh)
    bm.free()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def sphere_samples(count, radius=1.0):
    """Fibonacci points on a sphere, slightly wavy (so they are not cospherical), with
    their outward directions."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    phi = np.pi * (1.0 + 5 ** 0.5) * i
    s = np.sqrt(1.0 - z * z)
    directions = np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=1)
    wave = 1.0 + 0.02 * np.sin(5 * phi) * s
    return directions * (radius * wave)[:, None], directions


def point_mesh(name, points, normals=None):
    """A vertex-only mesh object, with a FLOAT_VECTOR point attribute 'normal' if given
    ('uos_normal' where Blender reserves 'normal' on meshes, as 3.4 does)."""
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(points))
    mesh.vertices.foreach_set("co", np.asarray(points, dtype=np.float32).ravel())
    if normals is not None:
        attribute = (mesh.attributes.new("normal", 'FLOAT_VECTOR', 'POINT')
                     or mesh.attributes.new("uos_normal", 'FLOAT_VECTOR', 'POINT'))
        attribute.data.foreach_set("vector", np.asarray(normals, dtype=np.float32).ravel())
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def test_operator_properties(addon):
    props = bpy.ops.object.uos_convert.get_rna_type().properties
    assert props["source"].default == 'AUTO'
    assert [item.identifier for item in props["source"].enum_items] == [
        'AUTO', 'VOLUME', 'WINDING', 'VERTICES', 'RAYCAST', 'POINTS', 'POINTS_WINDING']
    assert props["views"].default == 14
    assert (props["views"].hard_min, props["views"].hard_max) == (2, 1000)
    assert props["verification"].default == 'AUTO'
    assert [item.identifier for item in props["verification"].enum_items] == [
        'AUTO', 'VIEW_RAYS', 'SIGHT_LINES', 'BOTH', 'NONE']
    assert props["shell_thickness"].default == 0.0
    assert props["shell_thickness"].subtype == 'DISTANCE'
    for name in ("views", "verification", "shell_thickness"):
        assert props[name].description
    conversion = sys.modules[ADDON + ".convert"]
    assert set(conversion.VERIFICATIONS.values()) == {"auto", "view-rays", "sight-lines", "both", "none"}


def test_auto_closed_cube_uses_the_level_set(factory_scene, uos, capfd):
    select_only(bpy.data.objects["Cube"])
    obj = convert(resolution=RESOLUTION)
    assert obj["uos_method"] == "level set"
    assert float(obj["uos_voxel_size"]) == pytest.approx(2.0 / RESOLUTION, rel=1e-6)
    centres, radii = spheres_of(obj)
    assert len(radii) > 0 and np.all(np.abs(centres) <= 1.0 + 1e-4)
    assert "by level set (auto: closed mesh)" in capfd.readouterr().out


def test_explicit_raycast_on_the_open_cube(factory_scene, uos, capfd):
    cube = open_cube()
    select_only(cube)
    # 26 views: with 14 (faces and corners) no view looks through the top hole steeply
    # enough to see the lower middle of the walls from inside.
    obj = convert(source='RAYCAST', resolution=RESOLUTION, views=26)
    assert obj["uos_method"] == "ray casting"
    spacing = float(obj["uos_voxel_size"])
    assert spacing == pytest.approx(2.0 / RESOLUTION, rel=1e-3)
    out = capfd.readouterr().out
    assert "by ray casting from" in out and "ray spacing" in out and "auto:" not in out

    centres, radii = spheres_of(obj)
    assert len(radii) > 10 and np.all(radii > 0)
    assert np.all(np.abs(centres) <= 1.0 + 2 * spacing)

    # 9 x 9 samples on each of the five remaining faces lie near the union's surface.
    u, v = np.meshgrid(np.linspace(-1, 1, 9), np.linspace(-1, 1, 9))
    u, v = u.ravel(), v.ravel()
    one = np.ones_like(u)
    faces = [np.stack([u, v, -one], 1),
             np.stack([one, u, v], 1), np.stack([-one, u, v], 1),
             np.stack([u, one, v], 1), np.stack([u, -one, v], 1)]
    samples = np.concatenate(faces)
    gaps = surface_gap(samples, centres, radii)
    assert gaps.max() <= 3 * spacing, f"worst sample {samples[gaps.argmax()]} is {gaps.max():.4g} away"


def test_explicit_raycast_on_closed_uv_sphere(factory_scene, uos):
    ball = uv_sphere("Ball")
    select_only(ball)
    obj = convert(source='RAYCAST', resolution=RESOLUTION)
    assert obj["uos_method"] == "ray casting"
    spacing = float(obj["uos_voxel_size"])
    assert spacing == pytest.approx(2.0 / RESOLUTION, rel=1e-2)
    centres, radii = spheres_of(obj)
    assert len(radii) > 10
    assert np.linalg.norm(centres, axis=1).max() <= 1.0 + 2 * spacing
    extent = (np.abs(centres) + radii[:, None]).max(axis=0)
    assert extent == pytest.approx(np.ones(3), abs=2 * spacing)
    assert (np.linalg.norm(centres, axis=1) + radii).max() <= 1.0 + 2 * spacing


def test_points_with_normal_attribute(factory_scene, uos, capfd):
    points, normals = sphere_samples(600)
    dots = point_mesh("Dots", points, normals)
    dots.location = (1.0, 2.0, 3.0)
    dots.scale = (0.5, 0.5, 0.5)
    select_only(dots)
    obj = convert(source='POINTS')
    assert obj["uos_method"] == "point cloud"
    assert float(obj["uos_voxel_size"]) == 0.0
    assert obj["uos_boundary_points"] == 600
    centres, radii = spheres_of(obj)
    assert len(radii) > 10
    reach = np.linalg.norm(centres - np.array([1.0, 2.0, 3.0]), axis=1) + radii
    spacing = 0.5 * np.sqrt(4 * np.pi / 600)  # mean distance between the samples
    assert reach.max() <= 0.5 * 1.02 + 2 * spacing  # inside the (wavy) sphere of radius 0.5
    assert reach.max() >= 0.5 * 0.9  # and reaching its surface
    assert "by point cloud" in capfd.readouterr().out

    # Automatic picks the point route for a mesh without faces.
    select_only(dots)
    auto = convert()
    assert auto["uos_method"] == "point cloud"


def test_points_by_their_winding_number(factory_scene, uos, capfd):
    """Point Cloud (Winding Number): the points' own winding number makes a solid ball at
    the asked resolution; Winding Number on a mesh without faces takes the same route."""
    points, normals = sphere_samples(3000)
    dots = point_mesh("Dots", points, normals)
    dots.location = (1.0, 2.0, 3.0)
    dots.scale = (0.5, 0.5, 0.5)
    select_only(dots)
    obj = convert(source='POINTS_WINDING', resolution=RESOLUTION)
    assert obj["uos_method"] == "point-cloud winding number"
    voxel = float(obj["uos_voxel_size"])
    assert voxel == pytest.approx(1.0 / RESOLUTION, rel=0.1)  # the points span about 1 x 1 x 1
    assert obj["uos_boundary_points"] > 0
    centres, radii = spheres_of(obj)
    reach = np.linalg.norm(centres - np.array([1.0, 2.0, 3.0]), axis=1) + radii
    assert reach.max() <= 0.5 * 1.02 + 1.5 * voxel  # inside the (wavy) ball of radius 0.5
    # Solid: the centre and points halfway out are inside the union.
    for probe in ([0, 0, 0], [0.25, 0, 0], [0, -0.2, 0.1]):
        d = np.linalg.norm(centres - (np.array([1.0, 2.0, 3.0]) + probe), axis=1) - radii
        assert d.min() < 0, probe
    assert "by point-cloud winding number" in capfd.readouterr().out
    select_only(dots)
    again = convert(source='WINDING', resolution=RESOLUTION)
    assert again["uos_method"] == "point-cloud winding number"
    assert np.array_equal(spheres_of(again)[1], radii)


def test_points_without_normals_fail_cleanly(factory_scene, uos, addon):
    points, _ = sphere_samples(100)
    bare = point_mesh("Bare", points)
    select_only(bpy.data.objects["Cube"], bare)
    before = set(bpy.data.objects.keys())
    meshes_before = len(bpy.data.meshes)
    with pytest.raises(RuntimeError, match="'Bare'.*normal"):
        bpy.ops.object.uos_convert(source='POINTS', resolution=16)
    assert set(bpy.data.objects.keys()) == before  # the cube's spheres were not added either
    assert len(bpy.data.meshes) == meshes_before

    # The operator itself returns CANCELLED with exactly one error naming the object.
    operators = sys.modules[ADDON + ".operators"]
    conversion = sys.modules[ADDON + ".convert"]
    cls = operators.OBJECT_OT_uos_convert
    reports = []

    class Stand:  # the operator's methods on plain attributes (no RNA instance needed headless)
        _execute = cls._execute
        _convert = cls._convert
        _create_all = cls._create_all
        _make_object = staticmethod(cls._make_object)

        def report(self, kind, message):
            reports.append((set(kind), message))

    stand = Stand()
    for name, value in vars(conversion.ConvertOptions(source='POINTS')).items():
        setattr(stand, name, value)
    stand.simplify, stand.measure = 'NONE', False
    assert sys.modules[ADDON + ".jobs"].run(stand._execute(bpy.context)) == {'CANCELLED'}
    errors = [message for kind, message in reports if 'ERROR' in kind]
    assert len(errors) == 1 and "'Bare'" in errors[0] and "'normal'" in errors[0]
    assert set(bpy.data.objects.keys()) == before


def test_views_reach_the_native_code(factory_scene, uos):
    cube = open_cube()
    counts = {}
    for views in (6, 26):
        select_only(cube)
        obj = convert(source='RAYCAST', resolution=16, views=views)
        counts[views] = int(obj["uos_boundary_points"])
    assert counts[6] > 0 and counts[26] > counts[6]


@pytest.mark.parametrize("verification", ['NONE', 'SIGHT_LINES', 'BOTH'])
def test_verification_reaches_the_native_code(factory_scene, uos, capfd, verification):
    select_only(open_cube())
    convert(source='RAYCAST', resolution=16, verification=verification)
    expected = {'NONE': "none", 'SIGHT_LINES': "sight-lines", 'BOTH': "both"}[verification]
    assert f"verified by {expected}" in capfd.readouterr().out


class _Bar:
    """A window manager that records the progress bar's values."""

    def __init__(self):
        self.values = []

    def progress_update(self, value):
        self.values.append(value)


@pytest.mark.parametrize("source,verification", [
    ('AUTO', 'AUTO'), ('VOLUME', 'AUTO'), ('WINDING', 'AUTO'), ('VERTICES', 'AUTO'),
    ('RAYCAST', 'AUTO'), ('RAYCAST', 'VIEW_RAYS'), ('POINTS', 'AUTO'), ('POINTS', 'NONE')])
def test_progress_bar_fills_once_per_route(factory_scene, uos, addon, source, verification):
    """Each route's stages fill the object's share of the bar once, without going back: the
    library reports one fraction of the whole call, so the add-on needs no table of stages."""
    conversion = sys.modules[ADDON + ".convert"]
    jobs = sys.modules[ADDON + ".jobs"]
    bar = _Bar()
    progress = jobs._Progress(bar, 2)
    progress.start(1)  # the second of two objects: the second half of the bar
    options = conversion.ConvertOptions(source=source, verification=verification, resolution=16)
    cube = bpy.data.objects["Cube"]
    jobs.run(conversion.convert_mesh_object(uos, cube, bpy.context.evaluated_depsgraph_get(), options,
                                            progress.part(0.0, 0.8)))
    assert len(bar.values) > 2
    assert bar.values == sorted(bar.values)
    assert bar.values[0] == pytest.approx(0.5, abs=0.1)
    assert bar.values[-1] == pytest.approx(0.5 + 0.5 * 0.8)


@pytest.mark.skipif(not hasattr(bpy.types, "PointCloud"), reason="no point-cloud objects")
def test_point_cloud_object(factory_scene, uos):
    """A POINTCLOUD object (made by geometry nodes from a vertex mesh with 'normal')."""
    points, normals = sphere_samples(400)
    source = point_mesh("Samples", points, normals)
    cloud = bpy.data.objects.new("Cloud", bpy.data.pointclouds.new("Cloud"))
    bpy.context.scene.collection.objects.link(cloud)
    tree = bpy.data.node_groups.new("To Points", 'GeometryNodeTree')
    if hasattr(tree, "interface"):  # Blender 4.0+
        tree.interface.new_socket("Geometry", in_out='OUTPUT', socket_type='NodeSocketGeometry')
    else:
        tree.outputs.new('NodeSocketGeometry', "Geometry")
    output = tree.nodes.new("NodeGroupOutput")
    info = tree.nodes.new("GeometryNodeObjectInfo")
    info.inputs["Object"].default_value = source
    to_points = tree.nodes.new("GeometryNodeMeshToPoints")
    tree.links.new(info.outputs["Geometry"], to_points.inputs["Mesh"])
    tree.links.new(to_points.outputs["Points"], output.inputs[0])
    cloud.modifiers.new("GN", 'NODES').node_group = tree
    cloud.location = (0.0, 0.0, 5.0)

    select_only(cloud)
    obj = convert(source='VOLUME')  # point clouds always take the point route
    assert obj["uos_method"] == "point cloud"
    assert obj["uos_boundary_points"] == 400
    centres, radii = spheres_of(obj)
    reach = np.linalg.norm(centres - np.array([0.0, 0.0, 5.0]), axis=1) + radii
    assert reach.max() <= 1.02 + 2 * np.sqrt(4 * np.pi / 400)
    assert obj in sphere_objects()


def test_draw_shows_the_new_options(factory_scene, addon):
    from bl_helpers import RecordingLayout
    operators = sys.modules[ADDON + ".operators"]
    conversion = sys.modules[ADDON + ".convert"]

    class Stand:
        layout = RecordingLayout()

    for name, value in vars(conversion.ConvertOptions(source='RAYCAST')).items():
        setattr(Stand, name, value)
    Stand.simplify, Stand.measure = 'NONE', True
    operators.OBJECT_OT_uos_convert.draw(Stand, bpy.context)
    drawn = [name for _data, name in Stand.layout.props]
    for name in ("source", "size_mode", "resolution", "views", "verification", "shell_thickness"):
        assert name in drawn
