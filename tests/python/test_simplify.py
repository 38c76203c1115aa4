"""Simplification, budget fit and measures through the `uos` module and the CLI (issue 3)."""
import math
import subprocess

import numpy as np
import pytest


def inside_any(points, centers, radii, slack=1e-9):
    """For each point, whether some sphere holds it: each sphere tests the points of its slab
    along the points' longest axis (sorted along it; the slab a little wider than the sphere,
    for rounding)."""
    out = np.zeros(len(points), dtype=bool)
    axis = int(np.argmax(np.ptp(points, axis=0)))
    order = np.argsort(points[:, axis], kind="stable")
    xs = points[order, axis]
    pad = 1e-9 * (np.abs(points).max() + 1.0)
    for c, r in zip(centers, radii * (1 + slack)):
        lo, hi = np.searchsorted(xs, [c[axis] - r - pad, c[axis] + r + pad])
        idx = order[lo:hi]
        d2 = ((points[idx] - c) ** 2).sum(axis=1)
        out[idx[d2 <= r ** 2]] = True
    return out


def probe_points(centers, radii):
    """Centres and points at 0.99 r along the six axis directions of each sphere."""
    dirs = np.vstack([np.zeros(3), np.eye(3), -np.eye(3)])
    return (centers[:, None, :] + 0.99 * radii[:, None, None] * dirs[None, :, :]).reshape(-1, 3)


@pytest.fixture(scope="module")
def hand(uos, cgal_meshes):
    v, t = uos.read_mesh(str(cgal_meshes / "hand.off"))
    r = uos.convert_mesh(v, t, resolution=40)
    return v, t, r.centers, r.radii


def test_sphericity_contains_the_input_and_states_the_bound(uos, hand):
    _, _, c, r = hand
    s = uos.simplify(c, r, sphericity=0.95)
    assert 0 < len(s) < len(r) / 4
    assert s.sigma == 0.95
    assert s.error_bound == pytest.approx(2 * r.max() * (1 - 0.95) / 0.95)
    assert s.cluster.shape == (len(r),) and s.cluster.min() >= 0
    assert inside_any(probe_points(c, r), s.centers, s.radii).all()
    kept = uos.simplify(c, r, sphericity=0.95, remove_redundant=False)
    assert len(kept) - len(s) == s.redundant_removed > 0
    # removing the redundant spheres keeps the union: the kept set's probes stay covered
    assert inside_any(probe_points(kept.centers, kept.radii), s.centers, s.radii).all()


def test_count_never_increases_as_sigma_falls(uos, hand):
    _, _, c, r = hand
    counts = [len(uos.simplify(c, r, sphericity=s)) for s in (0.99, 0.97, 0.95, 0.9, 0.8)]
    assert counts == sorted(counts, reverse=True)


def test_count_mode_hits_the_target(uos, hand):
    _, _, c, r = hand
    for n in (1000, 120, 20):
        s = uos.simplify(c, r, count=n)
        assert abs(len(s) - n) <= 0.01 * n, (n, len(s))
        assert inside_any(c, s.centers, s.radii).all()


def test_tolerance_mode_bounds_the_reach(uos, hand):
    _, _, c, r = hand
    eps = 0.01
    s = uos.simplify(c, r, tolerance=eps)
    assert s.error_bound == eps
    assert inside_any(c, s.centers, s.radii).all()
    # every simplified sphere lies within eps of some input sphere it contains (Observation 3)
    d = np.sqrt(((s.centers[:, None, :] - c[None, :, :]) ** 2).sum(axis=2))
    reach = (d + s.radii[:, None] - r[None, :])
    contained = d + r[None, :] <= s.radii[:, None] * (1 + 1e-9)
    assert (np.where(contained, reach, np.inf).min(axis=1) <= eps * (1 + 1e-9)).all()


def test_simplify_needs_exactly_one_mode(uos, hand):
    _, _, c, r = hand
    with pytest.raises(uos.UosError, match="exactly one"):
        uos.simplify(c, r)
    with pytest.raises(uos.UosError, match="exactly one"):
        uos.simplify(c, r, sphericity=0.9, count=10)
    with pytest.raises(uos.UosError, match="sphericity"):
        uos.simplify(c, r, sphericity=1.5)
    with pytest.raises(uos.UosError, match="radii"):
        uos.simplify(c, r[:-1], sphericity=0.9)


def test_simplify_reports_progress_and_cancels(uos, hand):
    _, _, c, r = hand
    stages = []
    uos.simplify(c, r, sphericity=0.95, progress=lambda s, f: stages.append((s, f)))
    assert [s for s in dict.fromkeys(s for s, _ in stages)] == ["cluster", "redundant"]
    # One fraction of the whole: the clustering's part ends where the removal's begins.
    cluster_end = max(f for s, f in stages if s == "cluster")
    assert 0 < cluster_end < 1 and min(f for s, f in stages if s == "redundant") == cluster_end
    assert stages[-1] == ("redundant", 1.0)
    with pytest.raises(uos.Cancelled):
        uos.simplify(c, r, sphericity=0.95, progress=lambda s, f: False)


def test_redundant_spheres(uos):
    c = np.array([[0, 0, 0], [0.2, 0, 0], [3, 0, 0], [3, 0, 0]], float)
    r = np.array([1.0, 0.5, 1.0, 1.0])
    assert uos.redundant_spheres(c, r).tolist() == [1, 3]


def test_fit_hits_the_count_and_measures_itself(uos, hand):
    v, t, c, r = hand
    f = uos.fit_spheres(c, r, v, t, 48)
    assert len(f) == 48
    diag = np.linalg.norm(v.max(axis=0) - v.min(axis=0))
    d = uos.surface_distance(f.centers, f.radii, v, t, spacing=diag / 350)  # another sampling
    assert abs(f.hausdorff - d.hausdorff) <= diag / 500 + d.accuracy
    assert abs(f.mean_distance - d.mean) <= diag / 500 + d.accuracy
    assert f.hausdorff < 0.035 * diag  # the target for the hand at 48 spheres
    assert uos.volume_overlap(f.centers, f.radii, v, t).iou >= 0.90


def test_conservative_fit_contains_the_mesh(uos, hand):
    v, t, c, r = hand
    f = uos.fit_spheres(c, r, v, t, 48, conservative=True)
    assert len(f) == 48
    # independent of the fit's own samples: random points on the triangles (own seed)
    rng = np.random.default_rng(2024)
    tri = v[t]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    pick = rng.choice(len(t), size=60000, p=area / area.sum())
    a, b = rng.random((2, 60000, 1))
    flip = (a + b) > 1
    a, b = np.where(flip, 1 - a, a), np.where(flip, 1 - b, b)
    points = tri[pick, 0] + a * (tri[pick, 1] - tri[pick, 0]) + b * (tri[pick, 2] - tri[pick, 0])
    assert inside_any(points, f.centers, f.radii).all()     # the surface
    assert inside_any(c, f.centers, f.radii).all()          # every dense centre (interior points)
    plain = uos.fit_spheres(c, r, v, t, 48)                 # the check can fail: the plain fit does not contain
    assert not inside_any(points, plain.centers, plain.radii).all()


def test_fit_bad_input(uos, hand):
    v, t, c, r = hand
    with pytest.raises(uos.UosError, match="count"):
        uos.fit_spheres(c, r, v, t, 0)
    with pytest.raises(uos.UosError, match="inside"):
        uos.fit_spheres(c + 100.0, r, v, t, 8)


def test_measures_of_one_and_two_spheres(uos):
    m = uos.measure_union(np.zeros((1, 3)), np.array([2.0]))
    assert m.volume == pytest.approx(4 / 3 * math.pi * 8, rel=1e-9)
    assert m.area == pytest.approx(4 * math.pi * 4, rel=1e-9)
    assert np.allclose(m.inertia, np.eye(3) * 0.4 * m.volume * 4)
    # two unit spheres at distance 1: volume 2 V - lens, lens = pi (4 + d) (2 - d)^2 / 12
    c = np.array([[0, 0, 0], [1, 0, 0]], float)
    m = uos.measure_union(c, np.ones(2))
    lens = math.pi * (4 + 1) * (2 - 1) ** 2 / 12
    assert m.volume == pytest.approx(2 * 4 / 3 * math.pi - lens, rel=1e-8)
    assert np.allclose(m.centroid, [0.5, 0, 0], atol=1e-8)
    assert m.area == pytest.approx(2 * 4 * math.pi - 2 * 2 * math.pi * 0.5, rel=1e-8)


def run(cli, *args, timeout=120):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def hand_ply(cli, cgal_meshes, tmp_path_factory):
    out = tmp_path_factory.mktemp("simplify") / "hand.ply"
    proc = run(cli, "convert", cgal_meshes / "hand.off", "-o", out, "--resolution", 40, "-q")
    assert proc.returncode == 0, proc.stderr
    return out


def test_cli_simplify_help(cli):
    out = run(cli, "simplify", "--help")
    for opt in ("--sphericity", "--tolerance", "--count", "--fit", "--mesh", "--keep-redundant"):
        assert opt in out.stdout, opt


def test_cli_simplify_count_and_fit(uos, cli, hand_ply, cgal_meshes, tmp_path):
    out = tmp_path / "s.ply"
    proc = run(cli, "simplify", hand_ply, "-o", out, "--count", 200)
    assert proc.returncode == 0, proc.stderr
    assert abs(len(uos.read_spheres(str(out))[1]) - 200) <= 2
    fit = tmp_path / "f.ply"
    proc = run(cli, "simplify", hand_ply, "-o", fit, "--count", 32, "--fit", "--mesh", cgal_meshes / "hand.off")
    assert proc.returncode == 0, proc.stderr
    assert len(uos.read_spheres(str(fit))[1]) == 32
    assert "Hausdorff" in proc.stderr


def test_cli_simplify_errors_leave_no_file(cli, hand_ply, tmp_path):
    out = tmp_path / "never.ply"
    proc = run(cli, "simplify", hand_ply, "-o", out, "--count", 10, "--fit")
    assert proc.returncode == 1 and "--mesh" in proc.stderr and not out.exists()
    proc = run(cli, "simplify", tmp_path / "missing.ply", "-o", out, "--count", 10)
    assert proc.returncode == 1 and "missing.ply" in proc.stderr and not out.exists()
    proc = run(cli, "simplify", hand_ply, "-o", out, "--sphericity", 0.9, "--count", 10)
    assert proc.returncode != 0 and not out.exists()


def test_cli_stats(uos, cli, hand_ply, cgal_meshes, tmp_path):
    out = tmp_path / "s.ply"
    assert run(cli, "simplify", hand_ply, "-o", out, "--count", 100, "-q").returncode == 0
    proc = run(cli, "stats", out, "--mesh", cgal_meshes / "hand.off")
    assert proc.returncode == 0, proc.stderr
    c, r = uos.read_spheres(str(out))
    volume = float(next(l for l in proc.stdout.splitlines() if l.startswith("volume:")).split()[1])
    assert volume == pytest.approx(uos.measure_union(c, r).volume, rel=1e-6)
    assert f"spheres:  {len(r)}" in proc.stdout
    assert "Hausdorff" in proc.stdout and "volume IoU 0." in proc.stdout


def test_example_simplify_hand_runs(tmp_path):
    """examples/simplify_hand.py runs and writes its four sphere sets."""
    import os
    import sys
    from conftest import PYTHON_DIR, REPO
    env = dict(os.environ, PYTHONPATH=str(PYTHON_DIR))
    proc = subprocess.run([sys.executable, str(REPO / "examples" / "simplify_hand.py"), "--count", "16",
                           "--out", str(tmp_path)], capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    assert "fit 16 conservative" in proc.stdout
    assert len(list(tmp_path.glob("*.ply"))) == 4


def test_count_mode_reaches_counts_a_sphericity_jumps_over(uos):
    """Blender's default cube at resolution 16: its symmetric spheres merge many at a time, so
    no sphericity gives 300 (the nearest gave 291 and count mode failed); merging pairs down
    from the fewest counts over the target reaches it exactly, the union still containing
    the input's (probes on the input spheres)."""
    v = np.array([(x, y, z) for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    t = np.array([tri for q in quads for tri in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))], dtype=np.int64)
    r = uos.convert_mesh(v, t, resolution=16)
    for n in (300, 291, 250):
        s = uos.simplify(r.centers, r.radii, count=n)
        assert len(s.radii) == n
        assert inside_any(probe_points(r.centers, r.radii), s.centers, s.radii).all()
