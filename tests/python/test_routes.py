"""One conversion entry point: the routes, their names and the automatic choice are the
library's (uos.routes, uos.choose_mesh_route); `uos convert --source` and
uos.convert_mesh(source=...) only parse and forward. The winding-number route on open meshes
and sheets, from the module and the command line."""
import re
import subprocess

import numpy as np
import pytest

import shapes

RES = 32
ROUTE_NAMES = ["auto", "volume", "winding", "vertices", "raycast", "scan"]
NAMES_LISTED = "auto, volume, winding, vertices, raycast, scan"


def run(cli, *args, timeout=120):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=timeout)


def write_off(path, v, f):
    path.write_text("OFF\n%d %d 0\n" % (len(v), len(f))
                    + "".join("%r %r %r\n" % tuple(map(float, p)) for p in v)
                    + "".join("3 %d %d %d\n" % tuple(map(int, t)) for t in f))
    return path


def open_box():
    """The unit box without its two top (+z) triangles: 4 border edges."""
    v, f = shapes.box()
    top = v[f][:, :, 2].min(axis=1) > 0.49
    assert top.sum() == 2
    return v, f[~top]


def summary(stderr):
    m = re.search(r"^(\d+) boundary points -> (\d+) spheres", stderr, re.M)
    assert m, stderr
    return int(m.group(1)), int(m.group(2))


def plane(tilted):
    """A 1 x 1 square sheet: in z = 0 (axis-aligned, on a voxel plane) or tilted."""
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    if tilted:
        a = 0.3
        rot = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
        v = v @ rot.T + 0.0137
    return v, np.array([[0, 1, 2], [0, 2, 3]])


@pytest.fixture(scope="module")
def holes(uos, cgal_meshes):
    path = cgal_meshes / "holes.off"
    v, f = uos.read_mesh(str(path))
    return path, np.asarray(v), np.asarray(f)


# ---------------------------------------------------------------------------------------
# The module

def test_routes_lists_the_librarys_routes(uos):
    routes = uos.routes()
    assert [name for name, _ in routes] == ROUTE_NAMES
    for name, description in routes:
        assert isinstance(description, str) and len(description) > 20, name
    described = dict(routes)
    assert "winding number" in described["winding"] and "shells" in described["winding"]
    assert "closed" in described["auto"] and "winding" in described["auto"]


def test_choose_mesh_route(uos, holes):
    v, f = shapes.box()
    assert uos.choose_mesh_route(v, f) == ("volume", "closed mesh")
    assert uos.choose_mesh_route(*open_box()) == ("winding", "mesh not closed (4 border edges)")
    _, hv, hf = holes
    border = uos.mesh_topology(hv, hf)["border_edges"]
    assert border > 0
    assert uos.choose_mesh_route(hv, hf, source="auto") == ("winding", f"mesh not closed ({border} border edges)")
    for name in ("volume", "winding", "vertices", "raycast"):
        assert uos.choose_mesh_route(hv, hf, source=name) == (name, "")
    assert uos.choose_mesh_route(v, f, source="Ray-Cast") == ("raycast", "")


@pytest.mark.parametrize("source, words", [
    ("bogus", ["bogus", NAMES_LISTED]),
    ("scan", ["scan", "not meshes"]),
])
def test_choose_mesh_route_errors(uos, source, words):
    with pytest.raises(uos.UosError) as e:
        uos.choose_mesh_route(*shapes.box(), source=source)
    for w in words:
        assert w in str(e.value)


def test_choose_mesh_route_needs_faces(uos):
    with pytest.raises(uos.UosError, match="no faces"):
        uos.choose_mesh_route(shapes.box()[0], np.zeros((0, 3), np.int64))


def test_convert_mesh_auto_is_the_librarys_choice(uos):
    v, f = shapes.box()
    closed = uos.convert_mesh(v, f, resolution=RES)
    assert (closed.route, closed.route_reason) == ("volume", "closed mesh")
    volume = uos.convert_mesh(v, f, resolution=RES, source="volume")
    assert (volume.route, volume.route_reason) == ("volume", "")
    np.testing.assert_array_equal(closed.radii, volume.radii)

    ov, of = open_box()
    auto = uos.convert_mesh(ov, of, resolution=RES)
    assert (auto.route, auto.route_reason) == ("winding", "mesh not closed (4 border edges)")
    winding = uos.convert_mesh(ov, of, resolution=RES, source="winding")
    assert (winding.route, winding.route_reason) == ("winding", "")
    assert len(auto) == len(winding) > 0
    np.testing.assert_array_equal(auto.radii, winding.radii)
    np.testing.assert_array_equal(auto.centers, winding.centers)
    # The open box's winding-number solid is the box, closed over the hole by the w = 1/2
    # surface (which bulges out of it a little).
    h = 1.0 / RES
    extent = (np.abs(auto.centers) + auto.radii[:, None]).max(axis=0)
    assert extent[:2] == pytest.approx([0.5, 0.5], abs=2 * h)
    assert (auto.centers[:, 2] - auto.radii).min() == pytest.approx(-0.5, abs=2 * h)
    assert 0.5 - 2 * h <= (auto.centers[:, 2] + auto.radii).max() <= 0.5 + 4 * h


@pytest.mark.parametrize("source", ["volume", "winding", "vertices", "raycast"])
def test_every_mesh_route_is_accepted(uos, source):
    r = uos.convert_mesh(*shapes.icosphere(2), source=source, resolution=16)
    assert r.route == source and r.route_reason == "" and len(r) > 0


def test_winding_route_stages(uos, holes):
    _, v, f = holes
    stages = []
    uos.convert_mesh(v, f, source="winding", resolution=24, progress=lambda s, x: stages.append(s) or True)
    for stage in ("orient", "winding number", "boundary points", "delaunay", "circumspheres", "classify"):
        assert stage in stages, (stage, sorted(set(stages)))
    with pytest.raises(uos.Cancelled):
        uos.convert_mesh(v, f, source="winding", resolution=24, progress=lambda s, x: s != "winding number")


@pytest.mark.parametrize("tilted", [True, False], ids=["tilted", "axis-aligned"])
def test_winding_makes_a_shell_of_a_sheet(uos, tilted):
    v, f = plane(tilted)
    r = uos.convert_mesh(v, f, source="winding", resolution=RES)
    assert r.route == "winding" and len(r) > 0
    assert r.shell_voxels > 0
    assert r.shell_thickness == pytest.approx(2 * r.voxel_size)  # the default: 2 voxels
    assert any("shells" in w for w in r.warnings), r.warnings
    # Auto takes the same route (a sheet is not closed) and so gives the same spheres.
    auto = uos.convert_mesh(v, f, resolution=RES)
    assert auto.route == "winding" and len(auto) == len(r)


def test_shell_thickness_reaches_the_winding_route(uos):
    v, f = plane(tilted=True)
    thin = uos.convert_mesh(v, f, source="winding", resolution=RES)
    thick = uos.convert_mesh(v, f, source="winding", resolution=RES, shell_thickness=0.2)
    assert thick.shell_thickness == pytest.approx(0.2)
    assert thick.shell_voxels > thin.shell_voxels
    with pytest.raises(uos.UosError, match="no sheet"):
        uos.convert_mesh(v, f, source="winding", resolution=RES, shell_thickness=-1.0)


def test_closed_mesh_has_no_shells(uos):
    r = uos.convert_mesh(*shapes.icosphere(2), source="winding", resolution=RES)
    assert r.shell_voxels == 0 and r.shell_thickness == 0.0


def test_verification_names_are_the_librarys(uos, holes):
    _, v, f = holes
    for given, name in (("sight-lines", "sight-lines"), ("sight lines", "sight-lines"),
                        ("view_rays", "view-rays"), ("both", "both"), ("none", "none")):
        r = uos.convert_mesh(v, f, source="raycast", resolution=16, verification=given)
        assert r.verification == name, given
    with pytest.raises(uos.UosError, match="view-rays"):
        uos.convert_mesh(v, f, source="raycast", resolution=16, verification="sideways")


# ---------------------------------------------------------------------------------------
# The command line

def test_help_lists_the_librarys_routes(uos, cli):
    out = run(cli, "convert", "--help")
    assert out.returncode == 0, out.stderr
    flat = " ".join(out.stdout.split())
    for name, description in uos.routes():
        assert f"{name} {' '.join(description.split())}" in flat, name
    assert "default auto" in flat


def test_cli_auto_open_mesh_takes_winding(uos, cli, holes, tmp_path):
    path, v, f = holes
    out = tmp_path / "holes.ply"
    proc = run(cli, "convert", path, "-o", out, "--resolution", RES)
    assert proc.returncode == 0, proc.stderr
    route, reason = uos.choose_mesh_route(v, f)
    assert route == "winding"
    assert f"\nroute: winding (auto: {reason})\n" in proc.stderr
    for stage in ("orient", "winding number", "delaunay", "classify"):
        assert any(stage in line and "done" in line for line in proc.stderr.splitlines()), stage
    ref = uos.convert_mesh(v, f, resolution=RES)
    centers, radii = uos.read_spheres(str(out))
    assert summary(proc.stderr) == (ref.boundary_point_count, len(ref.radii))
    np.testing.assert_allclose(radii, ref.radii, rtol=1e-6)
    np.testing.assert_allclose(centers, ref.centers, rtol=1e-6, atol=1e-6)


def test_cli_auto_closed_mesh_takes_volume(cli, tmp_path):
    mesh = write_off(tmp_path / "box.off", *shapes.box())
    proc = run(cli, "convert", mesh, "-o", tmp_path / "box.ply", "--resolution", 16)
    assert proc.returncode == 0, proc.stderr
    assert "\nroute: volume (auto: closed mesh)\n" in proc.stderr
    assert any("mesh to level set" in line and "done" in line for line in proc.stderr.splitlines())


def test_cli_source_winding(uos, cli, holes, tmp_path):
    path, v, f = holes
    out = tmp_path / "w.ply"
    proc = run(cli, "convert", path, "-o", out, "--source", "winding", "--resolution", RES)
    assert proc.returncode == 0, proc.stderr
    assert "\nroute: winding\n" in proc.stderr  # asked for: no reason
    ref = uos.convert_mesh(v, f, source="winding", resolution=RES)
    assert summary(proc.stderr) == (ref.boundary_point_count, len(ref.radii))
    assert f"at voxel size {ref.voxel_size:g}" in proc.stderr
    np.testing.assert_allclose(uos.read_spheres(str(out))[1], ref.radii, rtol=1e-6)


def test_cli_shell_thickness_applies_to_winding(uos, cli, tmp_path):
    v, f = plane(tilted=True)
    mesh = write_off(tmp_path / "sheet.off", v, f)
    out = tmp_path / "sheet.ply"
    for args in (["--source", "winding"], []):  # explicit, and auto (a sheet is not closed)
        proc = run(cli, "convert", mesh, "-o", out, "--resolution", RES, "--shell-thickness", 0.2, *args)
        assert proc.returncode == 0, proc.stderr
        ref = uos.convert_mesh(v, f, source="winding", resolution=RES, shell_thickness=0.2)
        assert ref.shell_voxels > 0
        assert f"became shells 0.2 thick ({ref.shell_voxels} voxels)\n" in proc.stderr, proc.stderr
        assert summary(proc.stderr) == (ref.boundary_point_count, len(ref.radii))
        np.testing.assert_allclose(uos.read_spheres(str(out))[1], ref.radii, rtol=1e-6)


def test_cli_unknown_source_lists_the_routes(cli, holes, tmp_path):
    path = holes[0]
    out = tmp_path / "out.ply"
    out.write_bytes(b"old")
    proc = run(cli, "convert", path, "-o", out, "--source", "levelset")
    assert proc.returncode != 0
    assert "levelset" in proc.stderr and NAMES_LISTED in proc.stderr, proc.stderr
    assert out.read_bytes() == b"old"


@pytest.mark.parametrize("given", ["view_rays", "view rays", "sight-lines", "Both"])
def test_cli_verification_spellings(uos, cli, holes, tmp_path, given):
    path, v, f = holes
    proc = run(cli, "convert", path, "-o", tmp_path / "o.ply", "--source", "raycast", "--resolution", 16,
               "--verification", given)
    assert proc.returncode == 0, proc.stderr
    name = uos.convert_mesh(v, f, source="raycast", resolution=16, verification=given).verification
    assert f"verification: {name}" in proc.stderr


@pytest.mark.parametrize("args, words", [
    (["--views", "6"], ["--views", "auto chose --source winding (mesh not closed (", "--source winding takes"]),
    (["--source", "winding", "--verification", "none"], ["--verification", "--source winding takes"]),
    (["--source", "winding", "--delta", "0.1"], ["--delta"]),
    (["--source", "volume", "--shell-thickness", "0.1"], ["--shell-thickness", "--source volume takes"]),
])
def test_cli_options_the_route_does_not_use(cli, holes, tmp_path, args, words):
    path = holes[0]
    proc = run(cli, "convert", path, "-o", tmp_path / "o.ply", *args, "-q")
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"uos: error: {path}: "), proc.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert not (tmp_path / "o.ply").exists()
