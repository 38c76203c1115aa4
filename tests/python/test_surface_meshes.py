"""uos.union_mesh / uos.blobby_mesh and `uos mesh`."""
import subprocess

import numpy as np
import pytest


def _volume(v, t):
    """Signed enclosed volume of a closed triangle mesh."""
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _closed(t):
    """Every edge is used by exactly two triangles, once in each direction."""
    edges = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    forward = {tuple(e) for e in edges}
    return len(forward) == len(edges) and all((b, a) in forward for a, b in forward)


def test_union_mesh_of_three_spheres_is_closed_outward_and_has_their_volume(uos):
    c = np.array([[0.0, 0, 0], [1.2, 0, 0], [0.5, 0.9, 0.2]])
    r = np.array([1.0, 0.7, 0.5])
    v, t = uos.union_mesh(c, r, voxel_size=0.02)
    assert v.shape[1] == 3 and t.shape[1] == 3 and t.dtype == np.int64
    assert _closed(t)
    exact = uos.measure_union(c, r).volume
    assert _volume(v, t) == pytest.approx(exact, rel=0.01)


def test_blobby_mesh_of_a_lone_sphere_is_the_sphere(uos):
    v, t = uos.blobby_mesh(np.array([[1.0, 2, 3]]), np.array([0.5]), 0.1, voxel_size=0.01)
    assert np.abs(np.linalg.norm(v - [1, 2, 3], axis=1) - 0.5).max() < 0.01
    assert _closed(t) and _volume(v, t) > 0


def test_bad_input_is_a_clear_error(uos):
    with pytest.raises(uos.UosError, match="blend"):
        uos.blobby_mesh(np.zeros((1, 3)), np.ones(1), 0.0)
    with pytest.raises(uos.UosError, match="empty"):
        uos.union_mesh(np.zeros((0, 3)), np.zeros(0))
    with pytest.raises(uos.UosError, match="adaptivity"):
        uos.union_mesh(np.zeros((1, 3)), np.ones(1), adaptivity=3)


def test_cli_mesh_writes_union_and_blobby_meshes(uos, cli, tmp_path):
    spheres = tmp_path / "s.ply"
    uos.write_spheres(str(spheres), np.array([[0.0, 0, 0], [1.5, 0, 0]]), np.array([1.0, 0.8]))
    for extra, name in (([], "union.obj"), (["--blobby", "0.3", "--adaptivity", "0.1"], "blobby.stl")):
        out = subprocess.run([cli, "mesh", str(spheres), "-o", str(tmp_path / name), *extra],
                             capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, out.stderr
        assert "closed" in out.stdout
        v, t = uos.read_mesh(str(tmp_path / name))[:2]
        assert len(t) > 100 and _volume(v, t) > 0
    bad = subprocess.run([cli, "mesh", str(spheres), "-o", str(tmp_path / "x.xyz")], capture_output=True, text=True)
    assert bad.returncode == 1 and "x.xyz" in bad.stderr and not (tmp_path / "x.xyz").exists()
