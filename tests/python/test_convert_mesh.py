"""convert_mesh on meshes built with numpy: shapes, bounds, voxel size, histogram,
boundary points, min radius, determinism, orientation, components, vertex route."""
import numpy as np
import pytest

import shapes

RES = 32


@pytest.fixture(scope="module")
def cube():
    return shapes.box()


@pytest.fixture(scope="module")
def cube_result(uos, cube):
    v, f = cube
    return uos.convert_mesh(v, f, resolution=RES, keep_boundary_points=True)


@pytest.fixture(scope="module")
def sphere_mesh():
    return shapes.icosphere(3)


@pytest.fixture(scope="module")
def sphere_result(uos, sphere_mesh):
    v, f = sphere_mesh
    return uos.convert_mesh(v, f, resolution=RES, keep_boundary_points=True)


def test_result_arrays(cube_result):
    r = cube_result
    assert r.centers.dtype == np.float64 and r.radii.dtype == np.float64
    assert r.centers.ndim == 2 and r.centers.shape[1] == 3
    n = r.centers.shape[0]
    assert n > 100
    assert r.radii.shape == (n,)
    assert len(r) == n
    assert np.all(np.isfinite(r.centers)) and np.all(np.isfinite(r.radii))
    assert np.all(r.radii > 0)
    assert r.delaunay_sphere_count >= n
    assert r.removed_small == 0
    assert r.warnings == []  # a closed manifold cube
    assert "delaunay" in r.stage_seconds
    assert all(s >= 0 for s in r.stage_seconds.values())


@pytest.mark.parametrize("which", ["cube", "sphere"])
def test_spheres_inside_grown_bounds(which, cube, cube_result, sphere_mesh, sphere_result):
    v, _ = cube if which == "cube" else sphere_mesh
    r = cube_result if which == "cube" else sphere_result
    lo, hi = v.min(axis=0), v.max(axis=0)
    margin = 2 * r.voxel_size
    assert np.all(r.centers - r.radii[:, None] >= lo - margin)
    assert np.all(r.centers + r.radii[:, None] <= hi + margin)


@pytest.mark.parametrize("which", ["cube", "sphere"])
def test_spheres_reach_the_extent(which, cube_result, sphere_result):
    # Both solids are centred on the origin: half extent 0.5 (cube) and 1 (sphere).
    r = cube_result if which == "cube" else sphere_result
    half = 0.5 if which == "cube" else 1.0
    reach = (np.abs(r.centers) + r.radii[:, None]).max(axis=0)
    assert np.all(np.abs(reach - half) <= 2 * r.voxel_size), reach


def test_sphere_largest_radius_is_the_sphere(sphere_result):
    r = sphere_result
    assert abs(r.radii.max() - 1.0) <= r.voxel_size
    big = r.centers[np.argmax(r.radii)]
    assert np.linalg.norm(big) <= r.voxel_size


def test_cube_largest_radius_is_half_side(cube_result):
    assert abs(cube_result.radii.max() - 0.5) <= cube_result.voxel_size


def test_default_voxel_size_is_longest_side_over_resolution(uos):
    v, f = shapes.box(lo=(0, 0, 0), hi=(1.0, 2.5, 0.75))
    r = uos.convert_mesh(v, f, resolution=RES)
    assert r.voxel_size == pytest.approx(2.5 / RES, rel=1e-12)
    r2 = uos.convert_mesh(v, f, resolution=20)
    assert r2.voxel_size == pytest.approx(2.5 / 20, rel=1e-12)


def test_given_voxel_size_is_used(uos, cube):
    v, f = cube
    r = uos.convert_mesh(v, f, voxel_size=0.04, resolution=7)  # voxel_size wins
    assert r.voxel_size == 0.04
    # Coarser voxels, fewer boundary points (about 1/h^2 of them).
    fine = uos.convert_mesh(v, f, voxel_size=0.02)
    assert fine.voxel_size == 0.02
    assert 2.5 < fine.boundary_point_count / r.boundary_point_count < 6


def test_histogram(uos, cube_result):
    r = cube_result
    edges, counts = r.histogram_edges, r.histogram_counts
    assert counts.dtype == np.uint64
    assert edges.shape == (counts.shape[0] + 1,)
    assert int(counts.sum()) == len(r.radii)
    assert edges[0] == pytest.approx(r.radii.min(), rel=1e-12)
    assert edges[-1] == pytest.approx(r.radii.max(), rel=1e-12)
    assert np.all(np.diff(edges) >= 0)
    e2, c2 = uos.radius_histogram(r.radii, bins=len(counts))
    np.testing.assert_array_equal(e2, edges)
    np.testing.assert_array_equal(c2, counts)


def test_boundary_points_near_surface(cube_result):
    r = cube_result
    bp = r.boundary_points
    assert bp.shape == (r.boundary_point_count, 3)
    assert bp.dtype == np.float64
    d = shapes.box_signed_distance(bp, (-0.5,) * 3, (0.5,) * 3)
    assert np.abs(d).max() <= r.voxel_size


def test_boundary_points_near_sphere_surface(sphere_result):
    r = sphere_result
    bp = r.boundary_points
    assert bp.shape == (r.boundary_point_count, 3)
    assert np.abs(np.linalg.norm(bp, axis=1) - 1.0).max() <= r.voxel_size


def test_boundary_points_not_kept_by_default(uos, cube):
    r = uos.convert_mesh(*cube, resolution=16)
    assert r.boundary_points.shape[0] == 0
    assert r.boundary_point_count > 0


@pytest.mark.parametrize("which", ["cube", "sphere"])
def test_sphere_to_point_ratio(which, cube_result, sphere_result):
    r = cube_result if which == "cube" else sphere_result
    ratio = len(r.radii) / r.boundary_point_count
    assert 1.5 <= ratio <= 4.5, ratio


def test_min_radius_filter(uos, cube, cube_result):
    v, f = cube
    full = cube_result
    cut = float(np.median(full.radii))
    r = uos.convert_mesh(v, f, resolution=RES, min_radius=cut)
    assert r.removed_small > 0
    assert len(full.radii) == len(r.radii) + r.removed_small
    assert np.all(r.radii >= cut)
    # Exactly the unfiltered spheres at or above the cut, in the same order.
    keep = full.radii >= cut
    np.testing.assert_array_equal(r.centers, full.centers[keep])
    np.testing.assert_array_equal(r.radii, full.radii[keep])
    assert r.histogram_edges[0] >= cut


def test_deterministic(uos, sphere_mesh):
    v, f = sphere_mesh
    a = uos.convert_mesh(v, f, resolution=RES)
    b = uos.convert_mesh(v, f, resolution=RES)
    np.testing.assert_array_equal(a.centers, b.centers)
    np.testing.assert_array_equal(a.radii, b.radii)
    assert a.boundary_point_count == b.boundary_point_count


@pytest.mark.parametrize("which", ["cube", "sphere"])
def test_flipped_faces_same_result(uos, which, cube, sphere_mesh):
    v, f = cube if which == "cube" else sphere_mesh
    a = uos.convert_mesh(v, f, resolution=RES)
    b = uos.convert_mesh(v, f[:, ::-1].copy(), resolution=RES)
    np.testing.assert_array_equal(a.centers, b.centers)
    np.testing.assert_array_equal(a.radii, b.radii)


def test_two_disjoint_cubes(uos):
    v1, f1 = shapes.box((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5))
    v2, f2 = shapes.box((1.5, -0.5, -0.5), (2.5, 0.5, 0.5))
    v = np.vstack([v1, v2])
    f = np.vstack([f1, f2 + len(v1)])
    topo = uos.mesh_topology(v, f)
    assert topo["components"] == 2 and topo["closed"]
    r = uos.convert_mesh(v, f, resolution=48)
    m = 2 * r.voxel_size
    lo_r = r.centers - r.radii[:, None]
    hi_r = r.centers + r.radii[:, None]
    in1 = np.all((lo_r >= v1.min(0) - m) & (hi_r <= v1.max(0) + m), axis=1)
    in2 = np.all((lo_r >= v2.min(0) - m) & (hi_r <= v2.max(0) + m), axis=1)
    assert in1.sum() > 100 and in2.sum() > 100
    # No sphere bridges the gap between the cubes.
    assert np.all(in1 | in2)
    # Same shape, same treatment: the two halves are about the same size.
    assert abs(int(in1.sum()) - int(in2.sum())) <= 0.1 * max(in1.sum(), in2.sum())
    assert r.radii[in1].max() == pytest.approx(0.5, abs=r.voxel_size)
    assert r.radii[in2].max() == pytest.approx(0.5, abs=r.voxel_size)


def test_translation_moves_spheres(uos, cube):
    v, f = cube
    a = uos.convert_mesh(v, f, voxel_size=1 / RES)
    b = uos.convert_mesh(v + np.array([3.0, -2.0, 5.0]), f, voxel_size=1 / RES)
    assert len(a.radii) == len(b.radii)
    assert np.sort(a.radii) == pytest.approx(np.sort(b.radii), abs=1e-5)
    assert b.centers.mean(axis=0) - a.centers.mean(axis=0) == pytest.approx([3.0, -2.0, 5.0], abs=1e-4)


def test_vertices_route_icosphere(uos, sphere_mesh):
    v, f = sphere_mesh
    r = uos.convert_mesh(v, f, source="vertices")
    assert r.voxel_size == 0
    assert r.boundary_point_count == len(v)
    assert len(r.radii) > 0 and np.all(r.radii > 0)
    assert np.all(np.linalg.norm(r.centers, axis=1) <= 1.0 + 1e-9)
    # Every vertex is on the unit sphere, so every Delaunay sphere is that sphere.
    assert r.radii == pytest.approx(np.ones_like(r.radii), abs=1e-9)


def test_vertices_route_ellipsoid(uos, sphere_mesh):
    v, f = sphere_mesh
    axes = np.array([1.0, 0.7, 0.5])
    r = uos.convert_mesh(v * axes, f, source="vertices")
    assert len(r.radii) > 0
    q = ((r.centers / axes) ** 2).sum(axis=1)
    assert np.all(q <= 1.0 + 1e-9)  # every centre inside the ellipsoid
    assert r.radii.max() <= 1.0 + 1e-9
