"""Convert's mesh routes are the library's: Automatic asks ``uos.choose_mesh_route`` (level set
for closed meshes, winding number for every other mesh with faces) and reports its reason;
Source = Winding Number makes shells of sheets; and Automatic on an open mesh gives the same
spheres as the ``uos`` command line tool and ``uos.convert_mesh``."""

import os
import subprocess
import sys

import bmesh
import bpy
import numpy as np
import pytest

from bl_helpers import ADDON, select_only, spheres_of

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD_DIR = os.path.abspath(os.environ.get("UOS_BUILD_DIR", os.path.join(REPO, "build")))
CLI = os.path.join(BUILD_DIR, "bin", "uos")
RESOLUTION = 32  # voxels along the longest side: 2 / 32 for the 2 x 2 x 2 cube


def convert(**options):
    assert bpy.ops.object.uos_convert('EXEC_DEFAULT', **options) == {'FINISHED'}
    return bpy.context.active_object


def open_cube():
    """The factory cube with its top (+Z) face deleted (4 border edges)."""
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


def plane(name, location=(0.0, 0.0, 0.0)):
    """A 2 x 2 plane in the XY plane (two triangles; Blender's default plane at the origin)."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2), (0, 2, 3)])
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    obj.location = location
    bpy.context.scene.collection.objects.link(obj)
    return obj


def surface_gap(points, centres, radii):
    """Per point, min over spheres of | |p - c| - r | (distance to the nearest sphere surface)."""
    gaps = np.empty(len(points))
    for start in range(0, len(points), 256):
        chunk = points[start:start + 256]
        distances = np.linalg.norm(chunk[:, None, :] - centres[None, :, :], axis=2)
        gaps[start:start + 256] = np.abs(distances - radii[None, :]).min(axis=1)
    return gaps


def test_routes_are_the_librarys(addon, uos):
    conversion = sys.modules[ADDON + ".convert"]
    names = [name for name, _description in uos.routes()]
    assert names == ["auto", "volume", "winding", "vertices", "raycast", "scan"]
    # Every mesh route of the Source menu is a uos route under its lower-case name.
    props = bpy.ops.object.uos_convert.get_rna_type().properties
    items = [item.identifier for item in props["source"].enum_items]
    assert set(conversion.MESH_ROUTES.values()) == set(items) - {'POINTS', 'POINTS_WINDING'}
    for name, item in conversion.MESH_ROUTES.items():
        assert name in names and item.lower() == name
    assert conversion.METHODS['WINDING'] == "winding number"
    assert "winding number" in props["source"].enum_items['WINDING'].description
    assert "shells" in props["source"].enum_items['WINDING'].description


def test_mesh_route_asks_the_library(addon, uos):
    conversion = sys.modules[ADDON + ".convert"]
    v = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                  [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], float)
    t = np.array([[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
                  [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]])
    assert conversion.mesh_route(uos, 'AUTO', v, t) == ('VOLUME', "closed mesh")
    assert conversion.mesh_route(uos, 'AUTO', v, t[2:]) == ('WINDING', "mesh not closed (4 border edges)")
    assert conversion.mesh_route(uos, 'AUTO', v, t[2:]) == (
        'WINDING', uos.choose_mesh_route(v, t[2:])[1])
    for item in ('VOLUME', 'WINDING', 'VERTICES', 'RAYCAST'):
        assert conversion.mesh_route(uos, item, v, t[2:]) == (item, "")
    no_faces = np.zeros((0, 3), np.int64)
    assert conversion.mesh_route(uos, 'AUTO', v, no_faces) == ('POINTS', "mesh without faces")
    assert conversion.mesh_route(uos, 'POINTS', v, t) == ('POINTS', "")
    assert conversion.mesh_route(uos, 'POINTS_WINDING', v, t) == ('POINTS_WINDING', "")
    assert conversion.mesh_route(uos, 'WINDING', v, no_faces) == ('POINTS_WINDING', "mesh without faces")
    with pytest.raises(conversion.ConversionError, match="no faces"):
        conversion.mesh_route(uos, 'VOLUME', v, no_faces)


def test_auto_open_cube_takes_the_winding_number(factory_scene, uos, capfd):
    cube = open_cube()
    select_only(cube)
    obj = convert(resolution=RESOLUTION)
    assert obj["uos_method"] == "winding number"
    voxel = float(obj["uos_voxel_size"])
    assert voxel == pytest.approx(2.0 / RESOLUTION, rel=1e-6)
    out = capfd.readouterr().out
    assert "by winding number (auto: mesh not closed (4 border edges)) from" in out, out
    assert "voxel size" in out and "verified by" not in out

    centres, radii = spheres_of(obj)
    assert len(radii) > 10 and np.all(radii > 0)
    assert np.all(np.abs(centres) <= 1.0 + 2 * voxel)
    # 9 x 9 samples on each of the five remaining faces lie near the union's surface.
    u, v = np.meshgrid(np.linspace(-1, 1, 9), np.linspace(-1, 1, 9))
    u, v = u.ravel(), v.ravel()
    one = np.ones_like(u)
    faces = [np.stack([u, v, -one], 1),
             np.stack([one, u, v], 1), np.stack([-one, u, v], 1),
             np.stack([u, one, v], 1), np.stack([u, -one, v], 1)]
    samples = np.concatenate(faces)
    gaps = surface_gap(samples, centres, radii)
    assert gaps.max() <= 3 * voxel, f"worst sample {samples[gaps.argmax()]} is {gaps.max():.4g} away"


def test_auto_closed_cube_still_takes_the_level_set(factory_scene, uos, capfd):
    select_only(bpy.data.objects["Cube"])
    obj = convert(resolution=RESOLUTION)
    assert obj["uos_method"] == "level set"
    assert "by level set (auto: closed mesh) from" in capfd.readouterr().out


def test_winding_on_a_flat_plane_makes_a_shell(factory_scene, uos, capfd):
    """Blender's default plane (at the origin): a sheet, made a shell 2 voxels thick."""
    sheet = plane("Plane")
    select_only(sheet)
    obj = convert(source='WINDING', resolution=RESOLUTION)
    assert obj["uos_method"] == "winding number"
    voxel = float(obj["uos_voxel_size"])
    assert voxel == pytest.approx(2.0 / RESOLUTION, rel=1e-6)
    out = capfd.readouterr().out
    assert "by winding number from" in out and "auto:" not in out
    assert "shells" in out  # the library's warning, reported
    centres, radii = spheres_of(obj)
    assert len(radii) > 10
    # A shell of thickness 2 voxels around the plane: within a voxel of z = 0 (plus a voxel
    # of slack), spanning the plane.
    assert (np.abs(centres[:, 2]) + radii).max() <= 2 * voxel
    extent = (np.abs(centres[:, :2]) + radii[:, None]).max(axis=0)
    assert extent == pytest.approx([1.0, 1.0], abs=2 * voxel)

    # Automatic takes the same route for it (a plane is not closed).
    select_only(sheet)
    auto = convert(resolution=RESOLUTION)
    assert auto["uos_method"] == "winding number"
    assert "(auto: mesh not closed (4 border edges))" in capfd.readouterr().out
    assert len(spheres_of(auto)[1]) == len(radii)


def test_shell_thickness_reaches_the_winding_route(factory_scene, uos):
    half = {}
    for thickness in (0.0, 0.4):
        sheet = plane(f"Sheet {thickness}", location=(0.0, 0.0, 0.3))
        select_only(sheet)
        obj = convert(source='WINDING', resolution=RESOLUTION, shell_thickness=thickness)
        centres, radii = spheres_of(obj)
        assert len(radii) > 10
        half[thickness] = (np.abs(centres[:, 2] - 0.3) + radii).max()
    voxel = 2.0 / RESOLUTION
    assert half[0.0] <= 2 * voxel  # default: 2 voxels thick
    assert half[0.4] == pytest.approx(0.2, abs=voxel)


class _ActiveLayout:
    """A layout that records, per property drawn, whether it was drawn active (each
    sub-layout has its own ``active``, as in Blender)."""

    def __init__(self, parent=None):
        self.parent = parent
        self.drawn = {} if parent is None else parent.drawn
        self.active = True
        self.use_property_split = False
        self.use_property_decorate = False

    def _active(self):
        return self.active and (self.parent is None or self.parent._active())

    def column(self, **_kwargs):
        return _ActiveLayout(self)

    row = box = split = column

    def prop(self, _data, name, **_kwargs):
        self.drawn[name] = self._active()

    def label(self, **_kwargs):
        pass

    def operator(self, *_args, **_kwargs):
        pass

    def separator(self, **_kwargs):
        pass


@pytest.mark.parametrize("source, active", [
    ('AUTO', True), ('WINDING', True), ('RAYCAST', True), ('VOLUME', False), ('VERTICES', False)])
def test_shell_thickness_is_active_for_the_routes_that_use_it(factory_scene, addon, source, active):
    operators = sys.modules[ADDON + ".operators"]
    conversion = sys.modules[ADDON + ".convert"]

    class Stand:
        layout = _ActiveLayout()

    for name, value in vars(conversion.ConvertOptions(source=source)).items():
        setattr(Stand, name, value)
    Stand.simplify, Stand.measure = 'NONE', True
    operators.OBJECT_OT_uos_convert.draw(Stand, bpy.context)
    assert Stand.layout.drawn["shell_thickness"] is active
    assert Stand.layout.drawn["resolution"] is (source != 'VERTICES')


def _holed_bunny(uos, bunny_path):
    """The bunny with its lowest 15% of triangles (by centroid height) removed, with float32
    coordinates (what a Blender mesh stores, so every front end sees the same numbers)."""
    vertices, triangles = uos.read_mesh(bunny_path)
    vertices = np.asarray(vertices, dtype=np.float32).astype(np.float64)
    triangles = np.asarray(triangles, dtype=np.int64)
    heights = vertices[triangles].mean(axis=1)[:, 1]
    low, high = vertices[:, 1].min(), vertices[:, 1].max()
    kept = triangles[heights > low + 0.15 * (high - low)]
    used = np.unique(kept)  # drop the vertices no triangle uses any more
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return vertices[used], remap[kept]


def _write_off(path, vertices, triangles):
    with open(path, "w") as fh:
        fh.write(f"OFF\n{len(vertices)} {len(triangles)} 0\n")
        fh.writelines("%r %r %r\n" % tuple(map(float, p)) for p in vertices)
        fh.writelines("3 %d %d %d\n" % tuple(map(int, t)) for t in triangles)


def test_automatic_matches_the_cli_and_the_module(factory_scene, uos, addon, bunny_path, tmp_path, capfd):
    """One open mesh, three front ends, one route: the same spheres."""
    resolution = 48
    vertices, triangles = _holed_bunny(uos, bunny_path)
    route, reason = uos.choose_mesh_route(vertices, triangles)
    assert route == "winding" and reason.startswith("mesh not closed (") and reason.endswith(" border edges)")

    # The command line tool, on the mesh written as OFF (exact float32 values).
    mesh_path = str(tmp_path / "holed_bunny.off")
    _write_off(mesh_path, vertices, triangles)
    read_back = uos.read_mesh(mesh_path)
    assert np.array_equal(read_back[0], vertices) and np.array_equal(read_back[1], triangles)
    cli_out = str(tmp_path / "cli.ply")
    proc = subprocess.run([CLI, "convert", mesh_path, "-o", cli_out, "--resolution", str(resolution)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert f"route: winding (auto: {reason})\n" in proc.stderr, proc.stderr
    cli_centres, cli_radii = uos.read_spheres(cli_out)

    # The module.
    ref = uos.convert_mesh(vertices, triangles, resolution=resolution)
    assert (ref.route, ref.route_reason) == ("winding", reason)

    # The add-on's Automatic, through the operator, on a Blender mesh of the same data.
    mesh_data = sys.modules[ADDON + ".mesh_data"]
    bunny = mesh_data.new_mesh_object("Holed Bunny", vertices, triangles, bpy.context.scene.collection)
    seen = mesh_data.evaluated_world_triangles(bunny, bpy.context.evaluated_depsgraph_get())
    assert np.array_equal(seen[0], vertices) and np.array_equal(seen[1], triangles)
    select_only(bunny)
    capfd.readouterr()
    obj = convert(resolution=resolution, measure=False)
    assert obj["uos_method"] == "winding number"
    assert f"by winding number (auto: {reason}) from" in capfd.readouterr().out
    addon_centres, addon_radii = spheres_of(obj)

    assert len(ref.radii) > 1000
    assert len(cli_radii) == len(ref.radii) == len(addon_radii)
    assert obj["uos_boundary_points"] == ref.boundary_point_count
    # Float precision: the CLI writes float32, the add-on stores float32 (the module: float64).
    for centres, radii in ((cli_centres, cli_radii), (addon_centres, addon_radii)):
        np.testing.assert_allclose(radii, ref.radii, rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose(centres, ref.centers, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(addon_radii, cli_radii)
