"""The winding-number route for oriented points: uos.convert_scan(source="winding") and
`uos convert --source winding` on a point-cloud PLY give the same spheres; a sampled sphere
becomes a solid ball, inward normals are flipped with a warning, a sheet of points becomes a
shell, and routes a point cloud cannot take are one clear error."""
import re
import subprocess

import numpy as np
import pytest

RES = 32


def run(cli, *args, timeout=120):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=timeout)


def lattice_fraction_inside(centers, radii, n=40):
    """The fraction of the n^3 lattice over [-1, 1]^3 that lies inside some sphere (strictly):
    each sphere tests the lattice points of its bounding box."""
    axis = np.linspace(-1.0, 1.0, n)
    step = 2.0 / (n - 1)
    inside = np.zeros((n, n, n), bool)
    for c, r in zip(centers, radii):
        a = np.clip(np.floor((c - r + 1.0) / step).astype(int), 0, n - 1)
        b = np.clip(np.ceil((c + r + 1.0) / step).astype(int), 0, n - 1)
        x, y, z = (axis[a[k]:b[k] + 1] - c[k] for k in range(3))
        box = (slice(a[0], b[0] + 1), slice(a[1], b[1] + 1), slice(a[2], b[2] + 1))
        inside[box] |= x[:, None, None] ** 2 + y[None, :, None] ** 2 + z[None, None, :] ** 2 < r * r
    return inside.mean()


def sphere_points(n=6000, seed=3):
    """Uniform random points on the unit sphere with their outward normals."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    p /= np.linalg.norm(p, axis=1)[:, None]
    return p, p.copy()


def read_spheres(uos, path):
    s = uos.read_spheres(str(path))
    return np.asarray(s[0]), np.asarray(s[1])


def test_sampled_sphere_becomes_a_ball(uos):
    p, n = sphere_points()
    r = uos.convert_scan(uos.RangeScan(p, n), source="winding", resolution=RES)
    assert r.route == "winding" and r.shell_voxels == 0 and not list(r.warnings)
    c, rad = np.asarray(r.centers), np.asarray(r.radii)
    v = r.voxel_size
    # Every sphere inside the ball up to a voxel; the centre deep inside; the union's
    # volume (by a lattice) within 10% of 4/3 pi.
    assert (np.linalg.norm(c, axis=1) + rad).max() <= 1 + 1.5 * v
    volume = lattice_fraction_inside(c, rad) * 8.0
    assert abs(volume / (4 / 3 * np.pi) - 1) < 0.1, volume
    # Inward normals: the same spheres and a warning.
    f = uos.convert_scan(uos.RangeScan(p, -n), source="winding", resolution=RES)
    assert np.array_equal(np.asarray(f.radii), rad)
    assert "normals point inwards" in list(f.warnings)[0]


def test_sheet_of_points_becomes_a_shell(uos):
    rng = np.random.default_rng(5)
    p = np.c_[rng.uniform(-0.5, 0.5, (4000, 2)), np.zeros(4000)]
    n = np.tile([0.0, 0.0, 1.0], (4000, 1))
    r = uos.convert_scan(uos.RangeScan(p, n), source="winding", resolution=RES)
    assert r.shell_voxels > 0
    assert r.shell_thickness == pytest.approx(2 * r.voxel_size)
    reach = np.abs(np.asarray(r.centers)[:, 2]) + np.asarray(r.radii)
    assert reach.max() <= r.shell_thickness / 2 + 1.5 * r.voxel_size
    # A negative thickness lets the sheet vanish: an error, not an empty result, or (where
    # overlapping splats add up to w > 1/2 just behind the sheet) specks below a voxel.
    try:
        bare = uos.convert_scan(uos.RangeScan(p, n), source="winding", resolution=RES, shell_thickness=-1)
    except uos.UosError as ex:
        assert "encloses nothing" in str(ex)
    else:
        assert len(bare.radii) <= len(r.radii) // 100
        assert np.asarray(bare.radii).max() < bare.voxel_size


def test_cli_and_module_agree_on_a_point_cloud(uos, cli, tmp_path):
    p, n = sphere_points(4000, 7)
    cloud = tmp_path / "ball.ply"
    uos.write_point_cloud(str(cloud), uos.RangeScan(p, n))
    out = tmp_path / "ball_spheres.ply"
    res = run(cli, "convert", cloud, "-o", out, "--source", "winding", "--resolution", RES)
    assert res.returncode == 0, res.stderr
    assert re.search(r"^route: winding$", res.stderr, re.M), res.stderr
    c, rad = read_spheres(uos, out)
    m = uos.convert_scan(uos.read_point_cloud(str(cloud)), source="winding", resolution=RES)
    assert len(rad) == len(m.radii)
    np.testing.assert_allclose(np.sort(rad), np.sort(np.asarray(m.radii)), rtol=1e-6)
    # auto keeps the scan route for point clouds
    res = run(cli, "convert", cloud, "-o", tmp_path / "scan.ply")
    assert res.returncode == 0, res.stderr
    assert "route: scan (auto: point-cloud PLY)" in res.stderr


def test_routes_a_point_cloud_cannot_take(uos, cli, tmp_path):
    p, n = sphere_points(500, 9)
    cloud = tmp_path / "ball.ply"
    uos.write_point_cloud(str(cloud), uos.RangeScan(p, n))
    out = tmp_path / "never.ply"
    res = run(cli, "convert", cloud, "-o", out, "--source", "volume")
    assert res.returncode != 0
    assert res.stderr.strip().count("\n") == 0, res.stderr
    assert str(cloud) in res.stderr and "takes --source scan or winding" in res.stderr
    assert not out.exists()
    # options of the other route are errors too
    res = run(cli, "convert", cloud, "-o", out, "--source", "winding", "--verification", "none")
    assert res.returncode != 0 and "--verification" in res.stderr and not out.exists()
    with pytest.raises(uos.UosError, match="scan or winding route"):
        uos.convert_scan(uos.RangeScan(p, n), source="raycast")
