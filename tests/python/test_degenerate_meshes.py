"""Degenerate and extreme meshes through every mesh route: an error or the right answer,
never garbage. A mesh with no area is an error; a mesh at 1e-9 or 1e9 scale, or 1e7 from the
origin, gives the spheres of the unit-scale mesh scaled and moved (the routes are scale and
translation invariant up to rounding)."""
import subprocess

import numpy as np
import pytest

from shapes import icosphere

ROUTES = ["volume", "winding", "vertices", "raycast"]


def _collinear_tetrahedron():
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], dtype=float)
    t = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.uint32)
    return v, t


def _repeated_corners():
    v, t = icosphere(2)
    return v, np.repeat(t[:, :1], 3, axis=1).astype(np.uint32)  # every face [v, v, v]


@pytest.mark.parametrize("route", ROUTES + ["auto"])
@pytest.mark.parametrize("make,words", [
    (_collinear_tetrahedron, "no area"),
    (_repeated_corners, "no area"),
    (lambda: (np.zeros((4, 3)), np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32)), "one point"),
])
def test_a_mesh_without_area_is_an_error(uos, route, make, words):
    v, t = make()
    with pytest.raises(uos.UosError, match=words):
        uos.convert_mesh(v, t, source=route, resolution=32)


def test_the_cli_names_the_file_of_a_mesh_without_area(cli, tmp_path):
    v, t = _collinear_tetrahedron()
    src = tmp_path / "line.off"
    src.write_text(f"OFF\n4 4 0\n" + "".join("%r %r %r\n" % tuple(p) for p in v) +
                   "".join("3 %d %d %d\n" % tuple(f) for f in t))
    out = tmp_path / "out.ply"
    r = subprocess.run([str(cli), "convert", str(src), "-o", str(out), "--resolution", "32"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1
    assert str(src) in r.stderr and "no area" in r.stderr, r.stderr
    assert not out.exists()


@pytest.mark.parametrize("route", ROUTES)
@pytest.mark.parametrize("scale,offset", [(1e-9, 0.0), (1e9, 0.0), (1.0, 1e7), (1e-9, 1e-3), (1e-6, 0.0)])
def test_scale_and_offset_give_the_unit_result_moved(uos, route, scale, offset):
    v, t = icosphere(3)
    # Radial jitter: the icosphere's vertices are cospherical, a Delaunay degeneracy where any
    # rounding (of 1e-3 as much as of 1e-9) changes the vertex route's spheres.
    v = v * np.random.default_rng(3).uniform(0.97, 1.0, size=(len(v), 1))
    res = 24
    unit = uos.convert_mesh(v, t, source=route, resolution=res)
    moved = uos.convert_mesh(v * scale + offset, t, source=route, resolution=res)
    # The same solid: as many spheres within a few percent, and the same volume-weighted
    # extent once mapped back (routes choose voxels and rays relative to the bounding box).
    n0, n1 = len(unit.radii), len(moved.radii)
    assert abs(n1 - n0) <= 0.05 * n0 + 4, (n0, n1)
    back_c = (moved.centers - offset) / scale
    back_r = moved.radii / scale
    assert np.all(np.isfinite(back_c)) and np.all(back_r > 0)
    for q in (50, 90, 100):
        assert np.percentile(back_r, q) == pytest.approx(np.percentile(unit.radii, q), rel=0.05)
    # every sphere inside the unit ball's solid up to a voxel (the conservative property)
    reach = np.linalg.norm(back_c, axis=1) + back_r
    assert reach.max() <= 1.0 + 2.0 / res * 2, reach.max()
    assert moved.voxel_size == pytest.approx(unit.voxel_size * scale, rel=1e-6) or route in ("vertices",)


@pytest.mark.parametrize("route", ROUTES)
def test_coordinates_beyond_1e30_are_refused(uos, route):
    # 1e300 went through ray casting to "cannot create std::vector larger than max_size()".
    v, t = icosphere(1)
    v = v.copy()
    v[3] = (1e300, 0.0, 0.0)
    with pytest.raises(uos.UosError, match="vertex 3 has a coordinate beyond 1e30"):
        uos.convert_mesh(v, t, source=route, resolution=16)
