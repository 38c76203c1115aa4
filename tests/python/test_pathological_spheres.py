"""Pathological sphere sets (issue 14, items 3 and 6): identical, nearly identical and
collinear spheres, sets at 1e-9 and 1e9 scale and 1e7 from the origin give a correct result
or a one-line error, through the CLI (simplify, stats, mesh, match, morph) and the module.

Before the fixes: 100,000 identical spheres overflowed the stack in CGAL's Kd_tree
(`uos simplify`) and hung `uos mesh` and `uos stats --mesh`; a collinear set matched its
own shifted copy at a shape distance of about 0.2, slowly; union and blobby meshes and the
volume overlap failed below 1e-8 ("Non-zero scale values required"); registering identical
spheres failed ("needs at least 2 distinct matched points"). No test here times anything:
the subprocess timeout is only a guard against hangs.
"""
import re
import subprocess

import numpy as np
import pytest

HANG_GUARD = 120  # seconds; each case finishes in a few


def run(cli, *args):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=HANG_GUARD)


def one_line_error(out, *words):
    """A failed run whose stderr is one line naming all of @p words."""
    assert out.returncode == 1, (out.returncode, out.stdout, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def identical(n, centre=(1.0, 2.0, 3.0), radius=0.5):
    return np.tile(np.array(centre, float), (n, 1)), np.full(n, radius)


def collinear(n=1000, seed=4):
    """n spheres on the line along (1, 2, 3) through the origin, uneven spacing and radii."""
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, 10.0, n))
    d = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    return t[:, None] * d, rng.uniform(0.1, 0.3, n)


def random_set(n=300, seed=7):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.0, 10.0, (n, 3)), rng.uniform(0.3, 0.8, n)


def apply(m, c):
    return c @ m[:3, :3].T + m[:3, 3]


# ---- identical and nearly identical spheres ------------------------------------------------

@pytest.fixture(scope="module")
def identical_file(uos, tmp_path_factory):
    """100,000 copies of one sphere (exact in the file's float32)."""
    path = tmp_path_factory.mktemp("identical") / "identical.ply"
    uos.write_spheres(str(path), *identical(100_000))
    return path


@pytest.mark.parametrize("mode", [[], ["--tolerance", "0.01"], ["--count", "1"], ["--sphericity", "1"],
                                  ["--keep-redundant"]])
def test_cli_simplify_of_identical_spheres_is_that_sphere(uos, cli, identical_file, tmp_path, mode):
    out_path = tmp_path / "out.ply"
    out = run(cli, "simplify", identical_file, "-o", out_path, "-q", *mode)
    assert out.returncode == 0, out.stderr
    c, r = uos.read_spheres(str(out_path))
    np.testing.assert_array_equal(c, [[1.0, 2.0, 3.0]])
    np.testing.assert_array_equal(r, [0.5])


def test_cli_simplify_of_identical_spheres_to_two_is_an_error(cli, identical_file, tmp_path):
    out = run(cli, "simplify", identical_file, "-o", tmp_path / "out.ply", "--count", "2", "-q")
    one_line_error(out, str(identical_file), "the target count 2 is more than the 1 spheres")


def test_module_simplify_of_nearly_identical_spheres(uos):
    # Within 1e-12 of one point (distinct in double): one cluster below sphericity 1 that
    # holds them all; at sphericity 1 (or tolerance 0) none holds another, so all stay.
    rng = np.random.default_rng(1)
    c = np.array([1.0, 2.0, 3.0]) + rng.uniform(-1e-12, 1e-12, (100_000, 3))
    r = np.full(len(c), 0.5)
    s = uos.simplify(c, r, sphericity=0.95)
    assert len(s.radii) == 1
    assert (np.linalg.norm(c - s.centers[0], axis=1) + r).max() <= s.radii[0] + 1e-9
    assert len(uos.simplify(c[:20_000], r[:20_000], tolerance=0.0, remove_redundant=False).radii) >= 19_800
    assert len(uos.simplify(c, r, count=1).radii) == 1


def test_cli_stats_of_identical_spheres_is_one_ball(cli, identical_file):
    out = run(cli, "stats", identical_file)
    assert out.returncode == 0, out.stderr
    volume = float(re.search(r"^volume:\s+(\S+)", out.stdout, re.M).group(1))
    area = float(re.search(r"^area:\s+(\S+)", out.stdout, re.M).group(1))
    assert volume == pytest.approx(4 / 3 * np.pi * 0.125, rel=1e-7)
    assert area == pytest.approx(np.pi, rel=1e-7)


def test_cli_mesh_and_stats_against_a_mesh_of_identical_spheres(uos, cli, identical_file, tmp_path):
    ball = tmp_path / "ball.obj"
    out = run(cli, "mesh", identical_file, "-o", ball)
    assert out.returncode == 0, out.stderr
    assert "100000 spheres" in out.stdout and "closed" in out.stdout
    v, _ = uos.read_mesh(str(ball))
    voxel = float(re.search(r"voxel size ([0-9.eE+-]+)", out.stdout).group(1))
    assert np.abs(np.linalg.norm(v - [1, 2, 3], axis=1) - 0.5).max() < voxel
    blob = tmp_path / "blob.obj"
    out = run(cli, "mesh", identical_file, "-o", blob, "--blobby", "0.05")
    assert out.returncode == 0, out.stderr
    assert "closed" in out.stdout
    v, _ = uos.read_mesh(str(blob))
    d = np.linalg.norm(v - [1, 2, 3], axis=1)
    assert d.max() - d.min() < 2 * voxel  # one atom of the copies' weight: a sphere
    assert 0.5 < d.mean() < 0.55 + voxel  # beyond one sphere, within its influence
    out = run(cli, "stats", identical_file, "--mesh", ball)  # hung in the union's sampling
    assert out.returncode == 0, out.stderr
    hausdorff = float(re.search(r"Hausdorff\s+(\S+)", out.stdout).group(1))
    spacing = float(re.search(r"distances sampled at (\S+)\)", out.stdout).group(1))
    # Within the sampling spacing (which surface_distance.cpp picks from the area of all
    # 100,000 copies, so coarsely).
    assert hausdorff < spacing


def test_cli_mesh_beyond_the_work_limit_is_a_one_line_error(cli, identical_file, tmp_path):
    out = run(cli, "mesh", identical_file, "-o", tmp_path / "m.obj", "--voxel-size", "0.0001")
    line = one_line_error(out, str(identical_file), "union mesh", "voxel visits", "voxel size of at least")
    suggested = float(re.search(r"at least ([0-9.eE+-]+)", line).group(1))
    # The suggestion is near the limit: a little finer fails, coarser works.
    one_line_error(run(cli, "mesh", identical_file, "-o", tmp_path / "m.obj", "--voxel-size", 0.9 * suggested),
                   "voxel size of at least")
    out = run(cli, "mesh", identical_file, "-o", tmp_path / "m.obj", "--voxel-size", 1.5 * suggested, "-q")
    assert out.returncode == 0, out.stderr


def test_cli_match_and_morph_of_identical_sets_cap_the_pairs(cli, identical_file, tmp_path):
    out = run(cli, "match", identical_file, identical_file)
    one_line_error(out, f"{identical_file} (A)", f"{identical_file} (B)", "too many pairs", "simplify")
    out = run(cli, "morph", identical_file, identical_file, "--frames", "2", "-o", tmp_path / "frames")
    one_line_error(out, str(identical_file), "too many pairs")
    assert not (tmp_path / "frames").exists()


def test_module_register_and_match_identical_spheres(uos):
    a = identical(500)
    b = identical(500, centre=(1.5, 2.3, 2.8))
    for kind in ("rigid", "similarity"):
        reg = uos.register_spheres(*a, *b, kind=kind)
        np.testing.assert_allclose(apply(reg.matrix, a[0]), b[0], atol=1e-9)
        assert reg.rms < 1e-9
    m = uos.match_spheres(*a, *b)
    assert m.shape_distance < 1e-12
    np.testing.assert_allclose(apply(m.alignment, a[0]), b[0], atol=1e-9)
    with pytest.raises(uos.UosError, match="affine fit needs at least 4 matched points"):
        uos.register_spheres(*a, *b, kind="affine")


# ---- collinear spheres -----------------------------------------------------------------------

def test_module_collinear_set_matches_its_shifted_copy(uos):
    # The shift rounds the centres off their line: the features used to take neighbours
    # from the slivers of that rounding, and the copy matched at about 0.2.
    a = collinear()
    shift = np.array([0.5, 0.3, -0.2])
    b = (a[0] + shift, a[1])
    m = uos.match_spheres(*a, *b)
    assert m.shape_distance < 1e-9
    assert (m.pairs[:, 0] == m.pairs[:, 1]).all()
    np.testing.assert_allclose(apply(m.alignment, a[0]), b[0], atol=1e-9)
    reg = uos.register_spheres(*a, *b)
    np.testing.assert_allclose(apply(reg.matrix, a[0]), b[0], atol=1e-9)  # the turn about the line is free
    assert abs(np.linalg.det(reg.matrix[:3, :3]) - 1) < 1e-9
    assert uos.shape_distance(*a, *b) < 1e-9
    assert uos.distance_matrix([a, b, a]).max() < 1e-9
    morph = uos.build_morph([a, b])
    centres, radii = morph.interpolate(1.0)
    assert morph.shape_distance[0] < 1e-9
    np.testing.assert_allclose(np.sort(radii), np.sort(b[1]), atol=1e-12)


def test_cli_collinear_match_prints_the_shift(uos, cli, tmp_path):
    # Dyadic coordinates: the float32 file holds them exactly, so A and B are collinear.
    rng = np.random.default_rng(5)
    t = np.sort(rng.choice(np.arange(1, 4000), 1000, replace=False)) / 64.0
    c = t[:, None] * np.array([1.0, 2.0, 3.0])
    r = rng.integers(8, 24, 1000) / 64.0
    shift = np.array([0.5, 0.25, -0.125])
    uos.write_spheres(str(tmp_path / "a.ply"), c, r)
    uos.write_spheres(str(tmp_path / "b.ply"), c + shift, r)
    out = run(cli, "match", tmp_path / "a.ply", tmp_path / "b.ply")
    assert out.returncode == 0, out.stderr
    distance = float(re.search(r"shape distance (\S+)", out.stdout).group(1))
    assert distance < 1e-6
    rows = [list(map(float, line.split())) for line in out.stdout.splitlines()[-4:]]
    m = np.array(rows)
    np.testing.assert_allclose(apply(m, c), c + shift, atol=1e-4)  # printed with 6 decimals


def test_module_collinear_against_a_random_set_finishes(uos):
    # The hardest case seen: a line against a cube (an exact assignment of long paths; at
    # 1,000 spheres each 27 s in `uos match` before, 10 s after).
    a = collinear(500)
    rng = np.random.default_rng(2)
    b = (rng.uniform(0, 10, (500, 3)), rng.uniform(0.1, 0.5, 500))
    m = uos.match_spheres(*a, *b)
    assert np.isfinite(m.shape_distance) and 0 < m.shape_distance < 3
    reg = uos.register_spheres(*a, *b)
    assert np.isfinite(reg.matrix).all() and reg.iterations >= 1


# ---- scale and offset ----------------------------------------------------------------------

TRANSFORMS = {"1e-9": (1e-9, 0.0), "1e9": (1e9, 0.0), "offset 1e7": (1.0, 1e7)}
SIMPLIFY = [dict(sphericity=0.9), dict(tolerance=0.05), dict(count=50)]  # tolerance in model units


@pytest.fixture(scope="module")
def reference(uos):
    """The unit set's results, computed once."""
    c0, r0 = random_set(200)
    out = dict(c=c0, r=r0, simplify=[uos.simplify(c0, r0, **kw) for kw in SIMPLIFY],
               measure=uos.measure_union(c0, r0), union=uos.union_mesh(c0, r0), blobby=uos.blobby_mesh(c0, r0, 0.2))
    v0, t0 = out["union"]
    out["iou"] = uos.volume_overlap(c0, r0, v0, t0).iou
    return out


@pytest.mark.parametrize("name", sorted(TRANSFORMS))
def test_scaled_or_far_sets_give_the_scaled_results(uos, reference, name):
    s, off = TRANSFORMS[name]
    c0, r0 = reference["c"], reference["r"]
    c, r = c0 * s + off, r0 * s
    # Simplification: the same count, the scaled spheres.
    for kw, ref in zip(SIMPLIFY, reference["simplify"]):
        got = uos.simplify(c, r, **{k: v * s if k == "tolerance" else v for k, v in kw.items()})
        assert len(got.radii) == len(ref.radii), kw
        np.testing.assert_allclose((got.centers - off) / s, ref.centers, atol=1e-6)
        np.testing.assert_allclose(got.radii / s, ref.radii, rtol=1e-6)
    # Measures.
    ref, got = reference["measure"], uos.measure_union(c, r)
    assert got.volume / s**3 == pytest.approx(ref.volume, rel=1e-7)
    assert got.area / s**2 == pytest.approx(ref.area, rel=1e-7)
    np.testing.assert_allclose((got.centroid - off) / s, ref.centroid, atol=1e-6)
    # Surfaces.
    for name, (v, t) in [("union", uos.union_mesh(c, r)), ("blobby", uos.blobby_mesh(c, r, 0.2 * s))]:
        v0, t0 = reference[name]
        assert len(t) == len(t0), name
        np.testing.assert_allclose((v - off) / s, v0, atol=1e-5)
    # Volume overlap against the union's own mesh.
    v0, t0 = reference["union"]
    got = uos.volume_overlap(c, r, v0 * s + off, t0)
    assert got.iou == pytest.approx(reference["iou"], abs=1e-3)
    # Matching against a shifted copy.
    shift = np.array([0.5, 0.3, -0.2]) * s
    m = uos.match_spheres(c, r, c + shift, r)
    assert m.shape_distance < 1e-9
    reg = uos.register_spheres(c, r, c + shift, r)
    np.testing.assert_allclose((apply(reg.matrix, c) - off) / s, (c + shift - off) / s, atol=1e-6)


@pytest.mark.parametrize("name", sorted(TRANSFORMS))
def test_scaled_or_far_collinear_and_identical_sets(uos, name):
    s, off = TRANSFORMS[name]
    c0, r0 = collinear(400)
    c, r = c0 * s + off, r0 * s
    ref, got = uos.simplify(c0, r0, sphericity=0.95), uos.simplify(c, r, sphericity=0.95)
    assert len(got.radii) == len(ref.radii)
    shift = np.array([0.5, 0.3, -0.2]) * s
    assert uos.match_spheres(c, r, c + shift, r).shape_distance < 1e-9
    ci, ri = identical(20_000)
    ci, ri = ci * s + off, ri * s
    x = uos.simplify(ci, ri, sphericity=0.95)
    assert len(x.radii) == 1 and x.radii[0] == ri[0]
    v, _ = uos.union_mesh(ci, ri)
    assert np.abs(np.linalg.norm(v - ci[0], axis=1) / s - 0.5).max() < 0.01
    assert uos.measure_union(ci, ri).volume / s**3 == pytest.approx(4 / 3 * np.pi * 0.125, rel=1e-7)
