"""The scan and ray-cast routes from Python: RangeScan, ray_cast_mesh, convert_scan,
point-cloud files, progress and cancellation, and bad input."""
import numpy as np
import pytest


def sphere_points(n, radius=1.0, seed=0):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    p /= np.linalg.norm(p, axis=1)[:, None]
    return radius * p


def test_ray_cast_scan_matches_the_mesh_route(uos, bunny):
    v, t = bunny
    scan = uos.ray_cast_mesh(v, t, views=6, resolution=40)
    assert len(scan) == len(scan.points) == len(scan.view) > 0
    assert scan.view_directions.shape == (6, 3) and not scan.view_has_position.any()
    assert scan.spacing == pytest.approx(np.ptp(v, axis=0).max() / 40)
    np.testing.assert_allclose(np.linalg.norm(scan.directions, axis=1), 1.0, atol=1e-12)
    # Every point was seen along its view's direction.
    np.testing.assert_array_equal(scan.directions, scan.view_directions[scan.view])
    direct = uos.convert_scan(scan)
    route = uos.convert_mesh(v, t, source="raycast", views=6, resolution=40)
    assert route.voxel_size == pytest.approx(scan.spacing)
    np.testing.assert_array_equal(direct.centers, route.centers)
    assert direct.verification == "both" and direct.view_count == 6
    assert direct.four_dot_inside - direct.removed_by_sight_lines - direct.removed_by_view_rays \
        + direct.skin_spheres - direct.removed_small == len(direct)


def test_point_cloud_file_round_trip_converts_the_same(uos, bunny, tmp_path):
    v, t = bunny
    scan = uos.ray_cast_mesh(v, t, views=6, resolution=32)
    path = tmp_path / "scan.ply"
    uos.write_point_cloud(str(path), scan)
    assert uos.is_point_cloud_ply(str(path))
    back = uos.read_point_cloud(str(path))
    np.testing.assert_array_equal(back.points, scan.points)
    assert back.spacing == pytest.approx(scan.spacing)
    a, b = uos.convert_scan(scan), uos.convert_scan(back)
    assert len(a) == len(b)
    np.testing.assert_allclose(np.sort(a.radii), np.sort(b.radii), rtol=1e-5)


def test_scanner_and_normals_scans(uos):
    p = sphere_points(600)
    seen = p[p[:, 2] > 0.2]
    scan = uos.RangeScan(seen, scanner=(0.0, 0.0, 5.0))
    assert scan.view_has_position.tolist() == [True]
    to_scanner = np.array([0, 0, 5.0]) - seen
    np.testing.assert_allclose(scan.directions, to_scanner / np.linalg.norm(to_scanner, axis=1)[:, None])
    r = uos.convert_scan(scan)
    assert r.verification == "sight-lines" and len(r) > 0
    # Points with outward normals: spheres inside the unit sphere (up to a point spacing).
    q = sphere_points(2000, seed=1)
    r = uos.convert_scan(uos.RangeScan(q, q))
    assert r.verification == "sight-lines" and len(r) > 0
    reach = np.linalg.norm(r.centers, axis=1) + r.radii
    assert reach.max() <= 1.0 + 2 * r.scan_spacing


def test_progress_and_cancel(uos, bunny):
    v, t = bunny
    stages = []
    uos.convert_mesh(v, t, source="raycast", resolution=24, progress=lambda s, f: stages.append(s) or True)
    for stage in ("ray casting", "delaunay", "sight lines", "view rays"):
        assert stage in stages
    with pytest.raises(uos.Cancelled):
        uos.convert_mesh(v, t, source="raycast", resolution=24, progress=lambda s, f: s != "sight lines")


@pytest.mark.parametrize("make, words", [
    (lambda uos: uos.RangeScan(np.zeros((4, 3)), np.zeros((3, 3))), "directions"),
    (lambda uos: uos.RangeScan(np.zeros((4, 3)), np.zeros((4, 3))), "zero direction"),
    (lambda uos: uos.RangeScan(np.full((4, 3), np.nan), np.ones((4, 3))), "NaN"),
    (lambda uos: uos.RangeScan(np.zeros((4, 3))), "scanner"),
    (lambda uos: uos.RangeScan(np.zeros((4, 3)), np.ones((4, 3)), scanner=(0, 0, 1)), "not both"),
    (lambda uos: uos.RangeScan(np.ones((4, 3)), scanner=(1, 1, 1)), "scanner position"),
    (lambda uos: uos.RangeScan(np.zeros((4, 3)), np.ones((4, 3)), view=np.array([0, 0, 0, 1]),
                               view_directions=np.ones((1, 3))), "view"),
    (lambda uos: uos.convert_scan(uos.RangeScan(sphere_points(50), sphere_points(50)), verification="maybe"),
     "verification"),
    (lambda uos: uos.convert_scan(uos.RangeScan(sphere_points(3), sphere_points(3))), "at least 4"),
    (lambda uos: uos.view_directions(1), "at least 2"),
])
def test_bad_input_is_one_clear_error(uos, make, words):
    with pytest.raises(uos.UosError) as e:
        make(uos)
    assert words in str(e.value)


def test_bad_mesh_for_ray_casting(uos):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    with pytest.raises(uos.UosError, match="source"):
        uos.convert_mesh(v, np.array([[0, 1, 2]]), source="rays")
    with pytest.raises(uos.UosError, match="resolution"):
        uos.ray_cast_mesh(v, np.array([[0, 1, 2]]), resolution=1)
    with pytest.raises(uos.UosError, match="degenerate"):
        uos.ray_cast_mesh(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], float), np.array([[0, 1, 2]]))


def test_open_meshes_example_runs_and_reports_every_model():
    import subprocess
    import sys
    from pathlib import Path
    repo = Path(__file__).resolve().parents[2]
    proc = subprocess.run([sys.executable, str(repo / "examples" / "open_meshes.py"), "--resolution", "24"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 4 and all("Hausdorff" in line for line in lines)
    for line in lines:
        hausdorff = float(line.split("Hausdorff ")[1].split()[0])
        assert hausdorff < 8.0, line  # a few ray spacings at this coarse resolution


def test_duplicated_points_do_not_change_the_estimated_spacing(uos):
    q = sphere_points(800, seed=2)
    once = uos.convert_scan(uos.RangeScan(q, q))
    twice = uos.convert_scan(uos.RangeScan(np.vstack([q, q]), np.vstack([q, q])))
    assert twice.scan_spacing == pytest.approx(once.scan_spacing)
    assert len(twice) == len(once)
