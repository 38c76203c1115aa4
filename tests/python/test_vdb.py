"""VDB files: writing level sets and fog grids, listing, converting, grid errors."""
import numpy as np
import pytest

import shapes

RES = 48


@pytest.fixture(scope="module")
def knot(uos, cgal_meshes):
    v, f = uos.read_mesh(str(cgal_meshes / "knot1.off"))
    vs = float((v.max(0) - v.min(0)).max() / RES)
    return v, f, vs


@pytest.fixture(scope="module")
def knot_vdb(uos, knot, tmp_path_factory):
    v, f, vs = knot
    path = tmp_path_factory.mktemp("vdb") / "knot.vdb"
    uos.mesh_to_vdb(str(path), v, f, voxel_size=vs)
    return path


def test_mesh_to_vdb_lists_surface_grid(uos, knot_vdb):
    assert knot_vdb.stat().st_size > 0
    assert uos.vdb_grids(str(knot_vdb)) == [("surface", "float")]


def test_mesh_to_vdb_custom_grid_name(uos, tmp_path):
    v, f = shapes.box()
    p = tmp_path / "box.vdb"
    uos.mesh_to_vdb(str(p), v, f, voxel_size=0.05, grid="levelset")
    assert uos.vdb_grids(str(p)) == [("levelset", "float")]
    r = uos.convert_vdb(str(p), grid="levelset")
    assert r.voxel_size == pytest.approx(0.05)
    assert abs(r.radii.max() - 0.5) <= 0.05


def test_convert_vdb_matches_convert_mesh(uos, knot, knot_vdb):
    v, f, vs = knot
    from_mesh = uos.convert_mesh(v, f, voxel_size=vs)
    from_vdb = uos.convert_vdb(str(knot_vdb))
    assert from_vdb.voxel_size == pytest.approx(vs, rel=1e-6)
    n_mesh, n_vdb = len(from_mesh.radii), len(from_vdb.radii)
    assert abs(n_mesh - n_vdb) <= 0.05 * n_mesh, (n_mesh, n_vdb)
    assert abs(from_mesh.boundary_point_count - from_vdb.boundary_point_count) <= 0.05 * from_mesh.boundary_point_count
    assert from_vdb.radii.max() == pytest.approx(from_mesh.radii.max(), abs=vs)
    lo, hi = v.min(0) - 2 * vs, v.max(0) + 2 * vs
    assert np.all(from_vdb.centers - from_vdb.radii[:, None] >= lo)
    assert np.all(from_vdb.centers + from_vdb.radii[:, None] <= hi)


def test_convert_vdb_unknown_grid(uos, knot_vdb):
    with pytest.raises(uos.UosError) as e:
        uos.convert_vdb(str(knot_vdb), grid="nope")
    msg = str(e.value)
    assert "nope" in msg
    assert "surface" in msg  # lists the grids there are
    assert str(knot_vdb) in msg


@pytest.mark.parametrize("case", ["missing", "garbage"])
def test_convert_vdb_bad_file(uos, tmp_path, case):
    p = tmp_path / f"{case}.vdb"
    if case == "garbage":
        p.write_bytes(b"this is not a vdb file\n" * 10)
    for fn in (uos.convert_vdb, uos.vdb_grids):
        with pytest.raises(uos.UosError) as e:
            fn(str(p))
        assert str(p) in str(e.value)


@pytest.fixture(scope="module")
def fog_vdb(uos, tmp_path_factory):
    vs = 0.25
    origin = (1.0, 2.0, -3.0)
    sdf, center = shapes.sphere_sdf(40, radius=3.0, voxel_size=vs, origin=origin)
    fog = (sdf < 0).astype(np.float32)
    path = tmp_path_factory.mktemp("fog") / "fog.vdb"
    uos.dense_to_vdb(str(path), fog, voxel_size=vs, origin=origin)
    return path, center, vs, 3.0


def test_dense_to_vdb_fog_default_threshold(uos, fog_vdb):
    path, center, vs, radius = fog_vdb
    assert uos.vdb_grids(str(path)) == [("density", "float")]
    r = uos.convert_vdb(str(path))  # fog: threshold 0.5, inside above
    assert r.voxel_size == pytest.approx(vs)
    assert len(r.radii) > 100
    assert abs(r.radii.max() - radius) <= vs
    assert np.linalg.norm(r.centers[np.argmax(r.radii)] - center) <= vs
    assert np.all(np.linalg.norm(r.centers - center, axis=1) <= radius + vs)
    # The explicit default gives the same answer.
    r2 = uos.convert_vdb(str(path), threshold=0.5, inside="above")
    np.testing.assert_array_equal(r.radii, r2.radii)


@pytest.mark.parametrize("threshold", [2.0, -1.0])
def test_fog_threshold_out_of_range(uos, fog_vdb, threshold):
    path = fog_vdb[0]
    with pytest.raises(uos.UosError) as e:
        uos.convert_vdb(str(path), threshold=threshold)
    msg = str(e.value)
    assert "cross the threshold" in msg
    assert str(path) in msg


def test_convert_vdb_bad_inside(uos, fog_vdb):
    with pytest.raises(uos.UosError) as e:
        uos.convert_vdb(str(fog_vdb[0]), inside="sideways")
    assert "sideways" in str(e.value)
