"""convert_mesh rejects bad input with a UosError that says what is wrong (no crash)."""
import subprocess
import sys

import numpy as np
import pytest

import shapes
from conftest import PYTHON_DIR


def _cube():
    return shapes.box()


def _case(name):
    v, f = _cube()
    kw = {}
    if name == "empty":
        v, f = np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    elif name == "no_triangles":
        f = np.zeros((0, 3), np.int64)
    elif name == "nan_vertex":
        v = v.copy()
        v[3, 1] = np.nan
    elif name == "inf_vertex":
        v = v.copy()
        v[6, 2] = np.inf
    elif name == "index_out_of_range":
        f = f.copy()
        f[5, 2] = 8
    elif name == "negative_index":
        f = f.copy()
        f[2, 0] = -1
    elif name == "vertices_2_columns":
        v = v[:, :2]
    elif name == "vertices_1d":
        v = v.ravel()
    elif name == "triangles_4_columns":
        f = np.hstack([f, f[:, :1]])
    elif name == "triangles_1d":
        f = f.ravel()
    elif name == "resolution_1":
        kw = dict(resolution=1)
    elif name == "voxel_size_negative":
        kw = dict(voxel_size=-0.1)
    elif name == "voxel_size_nan":
        kw = dict(voxel_size=float("nan"))
    elif name == "memory_limit":
        kw = dict(resolution=512, memory_limit_gb=0.001)
    elif name == "source_bogus":
        kw = dict(source="bogus")
    elif name == "min_radius_negative":
        kw = dict(min_radius=-1.0)
    elif name == "source_scan":
        kw = dict(source="scan")  # a route, but not one for meshes
    elif name in ("single_point_mesh", "single_point_mesh_volume"):
        v = np.zeros((4, 3))  # all corners at one point: zero-size bounding box
        f = np.array([[0, 1, 2], [0, 2, 3]])
        if name.endswith("volume"):
            kw = dict(source="volume")
    elif name == "flat_square_volume":
        # A planar sheet: encloses no volume, so the level set has no solid to fill with
        # spheres (the default route, winding, makes it a shell: test_convert_mesh.py).
        v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
        f = np.array([[0, 1, 2], [0, 2, 3]])
        kw = dict(resolution=32, source="volume")
    elif name == "flat_square_without_shells":
        v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float) + 0.013
        f = np.array([[0, 1, 2], [0, 2, 3]])
        kw = dict(resolution=32, source="winding", shell_thickness=-1.0)
    elif name == "verification_bogus":
        kw = dict(source="raycast", verification="sideways")
    return v, f, kw


CASES = {
    "empty": ["empty", "0 vertices"],
    "no_triangles": ["empty", "0 triangles"],
    "nan_vertex": ["vertex 3", "NaN"],
    "inf_vertex": ["vertex 6", "infinite"],
    "index_out_of_range": ["triangle 5", "vertex 8", "only 8"],
    "negative_index": ["triangle 2", "vertex -1"],
    "vertices_2_columns": ["vertices", "(N, 3)"],
    "vertices_1d": ["vertices", "(N, 3)"],
    "triangles_4_columns": ["triangles", "(T, 3)"],
    "triangles_1d": ["triangles", "(T, 3)"],
    "resolution_1": ["resolution", "at least 2", "1"],
    "voxel_size_negative": ["voxel size", "-0.1"],
    "voxel_size_nan": ["voxel size"],
    "memory_limit": ["memory limit", "0.001"],
    "source_bogus": ["source", "bogus", "auto, volume, winding, vertices, raycast, scan"],
    "source_scan": ["scan", "not meshes"],
    "verification_bogus": ["sideways", "view-rays", "sight-lines"],
    "min_radius_negative": ["min radius"],
    "single_point_mesh": ["all its vertices are at one point"],
    "single_point_mesh_volume": ["all its vertices are at one point"],
    "flat_square_volume": ["encloses no volume"],
    "flat_square_without_shells": ["encloses nothing", "no sheet"],
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_convert_mesh_error(uos, name):
    v, f, kw = _case(name)
    with pytest.raises(uos.UosError) as e:
        uos.convert_mesh(v, f, **kw)
    assert type(e.value) is uos.UosError  # not Cancelled, not a bare RuntimeError
    msg = str(e.value)
    for word in CASES[name]:
        assert word in msg, f"{name}: {msg!r} lacks {word!r}"


def test_memory_limit_is_checked_before_allocating(uos):
    # At resolution 512 a tiny limit must refuse at once rather than start the work.
    import time
    v, f = _cube()
    t = time.perf_counter()
    with pytest.raises(uos.UosError, match="memory limit"):
        uos.convert_mesh(v, f, resolution=512, memory_limit_gb=0.001)
    assert time.perf_counter() - t < 1.0


def test_errors_do_not_crash_the_interpreter():
    # Run the error cases in a child interpreter: a crash (abort, segfault) would show as a
    # signal exit code instead of the marker line.
    code = f"""
import sys
sys.path.insert(0, {str(PYTHON_DIR)!r})
sys.path.insert(0, {str(__import__('pathlib').Path(__file__).parent)!r})
import numpy as np, uos, test_errors
for name in sorted(test_errors.CASES):
    v, f, kw = test_errors._case(name)
    try:
        uos.convert_mesh(v, f, **kw)
    except uos.UosError:
        pass
    else:
        raise SystemExit(name + ' did not raise')
print('survived')
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, (out.returncode, out.stderr)
    assert out.stdout.strip() == "survived"


def test_module_still_works_after_errors(uos):
    v, f = _cube()
    for name in ("nan_vertex", "index_out_of_range", "memory_limit"):
        vv, ff, kw = _case(name)
        with pytest.raises(uos.UosError):
            uos.convert_mesh(vv, ff, **kw)
    r = uos.convert_mesh(v, f, resolution=16)
    assert len(r.radii) > 0


# -- what fuzzing found in the vertex route (issue 14, cause 3) -------------------------------


def _tetrahedron():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    t = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return v, t


@pytest.mark.parametrize("source", ["vertices", "auto", "volume"])
def test_a_vertex_no_face_uses_is_ignored(uos, source):
    v, t = _tetrahedron()
    with_stray = np.vstack([v, [[5.0, 5.0, 5.0]]])  # CGAL's orientation crashed on it
    a = uos.convert_mesh(v, t, source=source, resolution=24)
    b = uos.convert_mesh(with_stray, t, source=source, resolution=24)
    assert len(b.radii) > 0
    if source == "vertices":  # the stray point is no boundary point: the same spheres
        np.testing.assert_array_equal(a.radii, b.radii)


def test_faces_that_all_repeat_one_vertex_are_an_error(uos):
    v, _ = _tetrahedron()
    t = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2]])
    with pytest.raises(uos.UosError):
        uos.convert_mesh(v, t, source="vertices")


def test_indices_that_are_not_whole_numbers_are_refused_not_cast(uos):
    """Triangle corners and view numbers: integers of any width, or whole floats. numpy's cast
    would truncate 0.9 to 0, turn NaN into INT64_MIN and drop a complex part."""
    v, f = _cube()
    want = uos.mesh_topology(v, f)
    for ok in (f.astype(np.int32), f.astype(np.uint16), f.astype(np.float64), f.tolist(), np.asfortranarray(f)):
        assert uos.mesh_topology(v, ok) == want
    bad_values = [(f + 0.9, "indices must be whole numbers, got 0.9 at position 0"),
                  (np.where(f == f[0, 1], np.nan, f * 1.0), "got nan at position 1"),
                  (np.where(f == f[0, 0], np.inf, f * 1.0), "got inf at position 0")]
    for t, words in bad_values:
        with pytest.raises(ValueError, match=words.replace(".", r"\.")):
            uos.mesh_topology(v, t)
        with pytest.raises(ValueError):
            uos.convert_mesh(v, t, resolution=8)
    for t in (f.astype(bool), f.astype(complex), f.astype(str), f.astype(object)):
        with pytest.raises(TypeError, match="indices must be an integer array, got dtype"):
            uos.mesh_topology(v, t)
    points = np.random.default_rng(1).random((10, 3))
    with pytest.raises(ValueError, match="whole numbers"):
        uos.RangeScan(points, directions=np.tile([0.0, 0, 1], (10, 1)), view=np.full(10, 0.5),
                      view_directions=np.array([[0.0, 0, 1]]))
