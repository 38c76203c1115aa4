"""`uos convert` on the ray-cast and range-scan routes (--source raycast / scan), as a subprocess."""
import re
import subprocess

import numpy as np
import pytest

import shapes

RES = 32  # rays along the longest side of the open cube


def run(cli, *args, timeout=120):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=timeout)


def summary(stderr):
    """(boundary points, spheres) of the summary line."""
    m = re.search(r"^(\d+) boundary points -> (\d+) spheres", stderr, re.M)
    assert m, stderr
    return int(m.group(1)), int(m.group(2))


def number_after(stderr, words):
    m = re.search(re.escape(words) + r" ([0-9.eE+-]+)", stderr)
    assert m, (words, stderr)
    return float(m.group(1))


def mesh_bounds(v, f):
    """Bounds of the vertices the triangles use (cube-ouvert.off lists a vertex no triangle uses)."""
    used = v[np.unique(f)]
    return used.min(0), used.max(0)


def within(centers, lo, hi, margin):
    return bool(np.all(centers >= np.asarray(lo) - margin) and np.all(centers <= np.asarray(hi) + margin))


def fibonacci_sphere(n, radius=1.0):
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    r = np.sqrt(1 - z * z)
    phi = np.pi * (1 + 5 ** 0.5) * i
    return radius * np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def scanner_files(uos, tmp_path, n=800, distance=20.0):
    """Two scanner files of a unit sphere: scanners at +-distance on x, each file holding the
    points of the sphere that its scanner sees (those in front of the tangent cone)."""
    pts = fibonacci_sphere(n)
    files, counts = [], []
    for sign in (1, -1):
        scanner = np.array([sign * distance, 0.0, 0.0])
        seen = pts[pts @ scanner > 1.0]  # p . s > r^2: the point faces the scanner
        path = tmp_path / f"scan{'+' if sign > 0 else '-'}x.ply"
        uos.write_point_cloud(str(path), uos.RangeScan(seen, scanner=scanner))
        files.append(path)
        counts.append(len(seen))
    return files, counts


# ---------------------------------------------------------------------------------------
# Ray casting open meshes
#
# The open cube's flat, axis-aligned faces give nearly coplanar ray-cast points whose Delaunay
# spheres can be huge and still pass the four-dot-product test; the library's view-ray
# verification refuses them (or, with 6 views, runs out of memory), so on the cube these tests
# verify by sight lines. holes.off takes the default (auto -> view rays).

@pytest.fixture(scope="module")
def meshes(uos, cgal_meshes):
    got = {}
    for name in ("cube-ouvert.off", "holes.off"):
        path = cgal_meshes / name
        v, f = uos.read_mesh(str(path))
        got[name] = (path, np.asarray(v), np.asarray(f))
    return got


MESH_CASES = {  # mesh: (CLI verification args, module verification, name printed)
    "cube-ouvert.off": (["--verification", "sight-lines"], "sight-lines", "sight-lines"),
    "holes.off": ([], "auto", "both"),
}


def test_help_lists_the_new_options(cli):
    out = run(cli, "convert", "--help")
    assert out.returncode == 0, out.stderr
    for word in ("--views", "--shell-thickness", "--verification", "--delta", "raycast", "scan",
                 "ray spacing", "scanner_position"):
        assert word in out.stdout, word


@pytest.mark.parametrize("name", list(MESH_CASES))
def test_raycast_open_mesh(uos, cli, meshes, tmp_path, name):
    path, v, f = meshes[name]
    args, method, printed = MESH_CASES[name]
    out = tmp_path / "open.ply"
    proc = run(cli, "convert", path, "-o", out, "--source", "raycast", "--resolution", RES, *args)
    assert proc.returncode == 0, proc.stderr
    err = proc.stderr
    assert "error" not in err and proc.stdout == ""
    spacing = number_after(err, "at ray spacing")
    assert "voxel size" not in err
    lo, hi = mesh_bounds(v, f)
    assert spacing == pytest.approx((hi - lo).max() / RES, rel=1e-3)
    assert "(14 views)" in err
    assert "route: raycast\n" in err  # asked for: no reason
    assert f"passed the four-dot-product test; verification: {printed}, " in err
    for stage in ("ray casting", "delaunay"):
        assert any(stage in line and "done" in line for line in err.splitlines()), stage
    centers, radii = uos.read_spheres(str(out))
    assert len(radii) > 0 and np.all(radii > 0)
    assert within(centers, lo, hi, 2 * spacing)
    # The same as the module's ray-cast route.
    ref = uos.convert_mesh(v, f, source="raycast", resolution=RES, verification=method)
    assert summary(err) == (ref.boundary_point_count, len(ref.radii))
    np.testing.assert_allclose(np.sort(radii), np.sort(ref.radii), rtol=1e-6)
    four_dot = int(re.search(r"^(\d+) of \d+ Delaunay spheres passed", err, re.M).group(1))
    assert four_dot == ref.four_dot_inside
    removed = ref.removed_by_view_rays + ref.removed_by_sight_lines
    assert removed > 0 and four_dot - removed - ref.removed_small + ref.skin_spheres == len(ref.radii)
    if printed == "both":
        assert f"{ref.removed_by_sight_lines} removed by sight lines, " in err
        assert f"{ref.removed_by_view_rays} removed by view rays (delta {ref.verification_delta:g})" in err
    else:
        assert f"{ref.removed_by_sight_lines} removed by sight lines\n" in err
        assert "view rays" not in err


def test_raycast_open_cube_with_defaults(uos, cli, meshes, tmp_path):
    path, v, f = meshes["cube-ouvert.off"]
    out = tmp_path / "open.ply"
    proc = run(cli, "convert", path, "-o", out, "--source", "raycast", "-q")
    assert proc.returncode == 0, proc.stderr
    centers, radii = uos.read_spheres(str(out))
    assert len(radii) > 0 and within(centers, *mesh_bounds(v, f), 2 * 2 / 128)


def test_raycast_voxel_size_is_the_ray_spacing(uos, cli, meshes, tmp_path):
    path, v, f = meshes["holes.off"]
    lo, hi = mesh_bounds(v, f)
    spacing = (hi - lo).max() / 40
    out = tmp_path / "open.ply"
    proc = run(cli, "convert", path, "-o", out, "--source", "raycast", "--voxel-size", spacing, "-q")
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    ref = uos.convert_mesh(v, f, source="raycast", voxel_size=spacing)
    assert ref.voxel_size == pytest.approx(spacing)
    _, r = uos.read_spheres(str(out))
    assert len(r) == len(ref.radii) > 0


def test_volume_on_the_open_cube_is_flagged_as_before(cli, meshes, tmp_path):
    # Unchanged by the new routes: the level set either warns or refuses, never silently.
    path = meshes["cube-ouvert.off"][0]
    out = tmp_path / "open.ply"
    proc = run(cli, "convert", path, "-o", out, "--source", "volume", "--resolution", RES, "-q")
    lines = proc.stderr.splitlines()
    if proc.returncode == 0:
        assert any(l.startswith("warning: ") and "not closed" in l for l in lines), proc.stderr
    else:
        assert proc.returncode == 1
        assert len(lines) == 1 and lines[0].startswith(f"uos: error: {path}: ") and "not closed" in lines[0]
        assert not out.exists()


@pytest.mark.parametrize("name", list(MESH_CASES))
def test_views_change_the_ray_cast(uos, cli, meshes, tmp_path, name):
    path, v, f = meshes[name]
    args, method, _ = MESH_CASES[name]
    got = {}
    for k in (6, 26):
        out = tmp_path / f"views{k}.ply"
        proc = run(cli, "convert", path, "-o", out, "--source", "raycast", "--resolution", RES, "--views", k,
                   *args)
        assert proc.returncode == 0, proc.stderr
        assert f"({k} views)" in proc.stderr
        ref = uos.convert_mesh(v, f, source="raycast", resolution=RES, views=k, verification=method)
        assert ref.view_count == k
        got[k] = summary(proc.stderr)
        assert got[k] == (ref.boundary_point_count, len(ref.radii))
        assert uos.read_spheres(str(out))[1].size == len(ref.radii) > 0
    assert got[6][0] < got[26][0]  # more views see more of the surface
    assert got[6][1] != got[26][1]


def test_shell_thickness_and_verification_reach_the_library(uos, cli, meshes, tmp_path):
    path, v, f = meshes["holes.off"]
    out = tmp_path / "o.ply"
    common = ["convert", path, "-o", out, "--source", "raycast", "--resolution", RES]
    for thickness in (-1, 0.05):
        proc = run(cli, *common, "--shell-thickness", thickness, "--verification", "sight-lines")
        ref = uos.convert_mesh(v, f, source="raycast", resolution=RES, shell_thickness=thickness,
                               verification="sight-lines")
        assert proc.returncode == 0, proc.stderr
        assert f"verification: sight-lines, {ref.removed_by_sight_lines} removed by sight lines\n" in proc.stderr
        assert summary(proc.stderr) == (ref.boundary_point_count, len(ref.radii))
        np.testing.assert_allclose(np.sort(uos.read_spheres(str(out))[1]), np.sort(ref.radii), rtol=1e-6)
    proc = run(cli, *common, "--verification", "both", "--delta", 0.2)
    assert proc.returncode == 0, proc.stderr
    assert re.search(r"verification: both, \d+ removed by sight lines, "
                     r"\d+ removed by view rays \(delta 0\.2\)\n", proc.stderr), proc.stderr
    proc = run(cli, *common, "--verification", "none")
    assert proc.returncode == 0, proc.stderr
    ref = uos.convert_mesh(v, f, source="raycast", resolution=RES, verification="none")
    assert "verification: none\n" in proc.stderr
    assert summary(proc.stderr)[1] == len(ref.radii) == ref.four_dot_inside - ref.removed_small + ref.skin_spheres


# ---------------------------------------------------------------------------------------
# Point-cloud PLY files

@pytest.fixture(scope="module")
def bunny_scan(uos, bunny, tmp_path_factory):
    path = tmp_path_factory.mktemp("scan") / "bunny-scan.ply"
    scan = uos.ray_cast_mesh(*bunny, resolution=48)
    uos.write_point_cloud(str(path), scan)
    return path, scan


def test_point_cloud_converts_by_default_as_a_scan(uos, cli, bunny, bunny_scan, tmp_path):
    path, scan = bunny_scan
    out = tmp_path / "bunny.ply"
    proc = run(cli, "convert", path, "-o", out)
    assert proc.returncode == 0, proc.stderr
    err = proc.stderr
    assert f"{path}: {len(scan)} points, 14 views, spacing {scan.spacing:g}" in err
    assert "verification: both, " in err  # auto: the spacing is known
    assert "route: scan (auto: point-cloud PLY)\n" in err
    assert "voxel size" not in err and "ray spacing" not in err
    assert f"at scan spacing {scan.spacing:g}" in err
    centers, radii = uos.read_spheres(str(out))
    assert len(radii) > 100
    v = np.asarray(bunny[0])
    assert within(centers, v.min(0), v.max(0), 2 * scan.spacing)
    ref = uos.convert_scan(uos.read_point_cloud(str(path)))
    assert summary(err) == (len(scan), len(ref.radii))
    np.testing.assert_allclose(np.sort(radii), np.sort(ref.radii), rtol=1e-6)
    # --source scan says the same.
    out2 = tmp_path / "bunny2.ply"
    proc = run(cli, "convert", path, "-o", out2, "--source", "scan", "-q")
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    assert out2.read_bytes() == out.read_bytes()


def test_scan_verification_options(uos, cli, bunny_scan, tmp_path):
    path, scan = bunny_scan
    out = tmp_path / "b.ply"
    proc = run(cli, "convert", path, "-o", out, "--verification", "none")
    assert proc.returncode == 0, proc.stderr
    ref = uos.convert_scan(scan, verification="none")
    assert summary(proc.stderr) == (len(scan), len(ref.radii))
    assert "verification: none\n" in proc.stderr
    proc = run(cli, "convert", path, "-o", out, "--delta", 3 * scan.spacing)
    assert proc.returncode == 0, proc.stderr
    ref = uos.convert_scan(scan, delta=3 * scan.spacing)
    assert f"{ref.removed_by_view_rays} removed by view rays (delta {3 * scan.spacing:g})" in proc.stderr
    assert summary(proc.stderr) == (len(scan), len(ref.radii))


def test_views_set_the_view_rays_of_a_normal_cloud(uos, cli, tmp_path):
    # Points with outward normals only: --views is the number of view-ray directions.
    pts = fibonacci_sphere(1500)
    path = tmp_path / "normals.ply"
    uos.write_point_cloud(str(path), uos.RangeScan(pts, pts))
    out = tmp_path / "n.ply"
    for k in (6, 26):
        proc = run(cli, "convert", path, "-o", out, "--views", k, "--verification", "view-rays")
        assert proc.returncode == 0, proc.stderr
        assert "normals only" in proc.stderr
        ref = uos.convert_scan(uos.read_point_cloud(str(path)), views=k, verification="view-rays")
        assert f"{ref.removed_by_view_rays} removed by view rays" in proc.stderr
        assert summary(proc.stderr) == (1500, len(ref.radii))


def test_two_scanner_files_merge(uos, cli, tmp_path):
    files, counts = scanner_files(uos, tmp_path)
    out = tmp_path / "merged.ply"
    proc = run(cli, "convert", *files, "-o", out)
    assert proc.returncode == 0, proc.stderr
    err = proc.stderr
    for path, n, x in zip(files, counts, ("20", "-20")):
        assert f"{path}: {n} points, scanner at ({x}, 0, 0)" in err
    assert f"merged scan: {sum(counts)} points from 2 files, 2 views" in err
    assert summary(err)[0] == sum(counts)
    assert "verification: sight-lines, " in err  # no spacing given: auto takes sight lines
    assert "route: scan (auto: point-cloud PLY files)\n" in err
    spacing = number_after(err, "at estimated point spacing")
    centers, radii = uos.read_spheres(str(out))
    assert len(radii) > 0
    assert within(centers, [-1, -1, -1], [1, 1, 1], 2 * spacing)
    # One file alone has fewer points.
    proc1 = run(cli, "convert", files[0], "-o", tmp_path / "one.ply")
    assert proc1.returncode == 0, proc1.stderr
    assert summary(proc1.stderr)[0] == counts[0]
    assert "merged scan" not in proc1.stderr


# ---------------------------------------------------------------------------------------
# Failures: exit 1, one "uos: error:" line naming the file, an existing output untouched.

def no_direction_ply(path):
    pts = fibonacci_sphere(20)
    path.write_text("ply\nformat ascii 1.0\nelement vertex 20\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n" + "".join("%r %r %r\n" % tuple(p) for p in pts))
    return path


@pytest.fixture(scope="module")
def inputs(uos, cgal_meshes, tmp_path_factory):
    d = tmp_path_factory.mktemp("inputs")
    files, _ = scanner_files(uos, d, n=200)
    vdb = d / "cube.vdb"
    v, f = shapes.box()
    uos.mesh_to_vdb(str(vdb), v, f, voxel_size=1 / 16)
    return {"mesh": cgal_meshes / "cube-ouvert.off", "pc": files[0], "pc2": files[1], "vdb": vdb,
            "bare": no_direction_ply(d / "bare.ply")}


BAD = {
    # name: (inputs, extra args, the input the error must name, words the error line must hold)
    # auto on the open cube resolves to winding, which takes no --views, --verification, --delta
    "views_auto": (["mesh"], ["--views", "6"], "mesh",
                   ["--views", "auto chose --source winding (mesh not closed (", "--source winding takes"]),
    "views_explicit_volume": (["mesh"], ["--source", "volume", "--views", "6"], "mesh", ["--views"]),
    "shell_volume": (["mesh"], ["--source", "volume", "--shell-thickness", "0.1"], "mesh",
                     ["--shell-thickness", "--source volume takes"]),
    "shell_vertices": (["mesh"], ["--source", "vertices", "--shell-thickness", "0.1"], "mesh",
                       ["--shell-thickness"]),
    "verification_auto": (["mesh"], ["--verification", "none"], "mesh", ["--verification", "winding"]),
    "verification_winding": (["mesh"], ["--source", "winding", "--verification", "none"], "mesh",
                             ["--verification", "--source winding takes"]),
    "delta_auto": (["mesh"], ["--delta", "0.1"], "mesh", ["--delta"]),
    "views_winding": (["mesh"], ["--source", "winding", "--views", "6"], "mesh", ["--views"]),
    "views_winding_point_cloud": (["pc"], ["--source", "winding", "--views", "6"], "pc",
                                  ["--views", "--source winding takes"]),
    "winding_vdb": (["vdb"], ["--source", "winding"], "vdb", ["volume only"]),
    "grid_mesh": (["mesh"], ["--grid", "surface"], "mesh", ["--grid"]),
    "threshold_raycast": (["mesh"], ["--source", "raycast", "--threshold", "0"], "mesh", ["--threshold"]),
    "resolution_vertices": (["mesh"], ["--source", "vertices", "--resolution", "32"], "mesh", ["--resolution"]),
    "views_vertices": (["mesh"], ["--source", "vertices", "--views", "6"], "mesh", ["--views"]),
    "scan_for_mesh": (["mesh"], ["--source", "scan"], "mesh", ["point-cloud"]),
    "two_meshes": (["mesh", "mesh"], [], "mesh", ["several"]),
    "two_inputs_raycast": (["mesh", "pc"], ["--source", "raycast"], "mesh", ["several"]),
    "delta_with_sight_lines": (["mesh"], ["--source", "raycast", "--verification", "sight-lines",
                                          "--delta", "0.1"], "mesh", ["--delta"]),
    "one_view": (["mesh"], ["--source", "raycast", "--views", "1"], "mesh", ["--views"]),
    "negative_delta": (["pc"], ["--delta=-1"], "pc", ["--delta"]),
    "resolution_scan": (["pc"], ["--resolution", "32"], "pc", ["--resolution"]),
    "voxel_size_scan": (["pc"], ["--voxel-size", "0.1"], "pc", ["--voxel-size"]),
    "shell_scan": (["pc"], ["--shell-thickness", "0.1"], "pc", ["--shell-thickness"]),
    "memory_limit_scan": (["pc"], ["--memory-limit", "4"], "pc", ["--memory-limit"]),
    "grid_scan": (["pc"], ["--grid", "x"], "pc", ["--grid"]),
    "vertices_for_point_cloud": (["pc"], ["--source", "vertices"], "pc", ["takes --source scan or winding"]),
    "raycast_for_point_cloud": (["pc"], ["--source", "raycast"], "pc", ["takes --source scan or winding"]),
    "volume_for_point_cloud": (["pc"], ["--source", "volume"], "pc", ["takes --source scan or winding"]),
    "mesh_among_scans": (["pc", "mesh"], [], "mesh", ["not a point-cloud PLY"]),
    "views_vdb": (["vdb"], ["--views", "6"], "vdb", ["--views"]),
    "raycast_vdb": (["vdb"], ["--source", "raycast"], "vdb", ["volume only"]),
    "verification_vdb": (["vdb"], ["--verification", "both"], "vdb", ["--verification"]),
    "two_vdbs": (["vdb", "vdb"], [], "vdb", ["several"]),
    "no_directions": (["bare"], [], "bare", ["normals", "view_x", "scanner_position"]),
    "no_directions_second": (["pc", "bare"], [], "bare", ["normals", "view_x", "scanner_position"]),
}


@pytest.mark.parametrize("quiet", [False, True], ids=["verbose", "quiet"])
@pytest.mark.parametrize("name", list(BAD))
def test_inapplicable_options_are_errors(uos, cli, inputs, tmp_path, name, quiet):
    names, extra, named, words = BAD[name]
    out = tmp_path / "out" / "spheres.ply"
    out.parent.mkdir()
    uos.write_spheres(str(out), np.array([[1.0, 2.0, 3.0]]), np.array([0.5]))
    before = out.read_bytes()
    proc = run(cli, "convert", *[inputs[n] for n in names], "-o", out, *extra, *(["-q"] if quiet else []))
    assert proc.returncode == 1, (proc.returncode, proc.stderr)
    lines = proc.stderr.splitlines()
    errors = [l for l in lines if l.startswith("uos: error:")]
    assert len(errors) == 1 and lines[-1] == errors[0], proc.stderr
    if quiet:
        assert lines == errors, proc.stderr
    assert errors[0].startswith(f"uos: error: {inputs[named]}: "), errors[0]
    for w in words:
        assert w in errors[0], (w, errors[0])
    assert "terminate called" not in proc.stderr
    assert out.read_bytes() == before
    assert [p.name for p in out.parent.iterdir()] == ["spheres.ply"]


def test_failure_writes_no_output(cli, inputs, tmp_path):
    out = tmp_path / "spheres.ply"
    proc = run(cli, "convert", inputs["bare"], "-o", out)
    assert proc.returncode == 1
    assert not out.exists() and list(tmp_path.iterdir()) == []
