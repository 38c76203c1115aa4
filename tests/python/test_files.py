"""Sphere PLY files: round trips, header, hand-written files, errors, atomic writes."""
import os

import numpy as np
import pytest


@pytest.fixture()
def spheres():
    rng = np.random.default_rng(7)
    centers = rng.normal(scale=10.0, size=(257, 3))
    radii = rng.uniform(0.01, 3.0, size=257)
    return centers, radii


def _header(path):
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    return data[:end].decode("ascii"), data[end:]


@pytest.mark.parametrize("ascii", [False, True])
def test_round_trip(uos, tmp_path, spheres, ascii):
    c, r = spheres
    p = tmp_path / ("s_ascii.ply" if ascii else "s_bin.ply")
    uos.write_spheres(str(p), c, r, ascii=ascii)
    c2, r2 = uos.read_spheres(str(p))
    assert c2.shape == c.shape and r2.shape == r.shape
    assert c2.dtype == np.float64 and r2.dtype == np.float64
    np.testing.assert_allclose(c2, c, rtol=1e-6, atol=0)
    np.testing.assert_allclose(r2, r, rtol=1e-6, atol=0)
    # Stored as float32: values read back are exactly the float32 roundings.
    np.testing.assert_array_equal(r2, r.astype(np.float32).astype(np.float64))
    assert not (tmp_path / (p.name + ".part")).exists()


def test_binary_header_and_payload(uos, tmp_path, spheres):
    c, r = spheres
    p = tmp_path / "s.ply"
    uos.write_spheres(str(p), c, r)
    header, body = _header(p)
    lines = header.splitlines()
    assert lines[0] == "ply"
    assert "format binary_little_endian 1.0" in lines
    assert f"element vertex {len(r)}" in lines
    props = [l for l in lines if l.startswith("property")]
    assert props == ["property float x", "property float y", "property float z", "property float radius"]
    # The payload is exactly N little-endian float32 records of (x, y, z, radius).
    assert len(body) == len(r) * 16
    rec = np.frombuffer(body, dtype="<f4").reshape(-1, 4)
    np.testing.assert_array_equal(rec[:, :3], c.astype(np.float32))
    np.testing.assert_array_equal(rec[:, 3], r.astype(np.float32))


def test_ascii_header(uos, tmp_path, spheres):
    c, r = spheres
    p = tmp_path / "s.ply"
    uos.write_spheres(str(p), c, r, ascii=True)
    header, body = _header(p)
    assert "format ascii 1.0" in header.splitlines()
    assert "property float radius" in header.splitlines()
    assert len(body.decode().split("\n")) >= len(r)


def test_read_hand_written_ascii(uos, tmp_path):
    p = tmp_path / "hand.ply"
    p.write_text(
        "ply\nformat ascii 1.0\ncomment written by hand\n"
        "element vertex 3\n"
        "property double radius\n"
        "property uchar red\n"
        "property float z\n"
        "property float y\n"
        "property float x\n"
        "end_header\n"
        "0.5 255 3 2 1\n"
        "1.25 0 6 5 4\n"
        "2 10 -1 -2 -3\n"
    )
    c, r = uos.read_spheres(str(p))
    np.testing.assert_array_equal(r, [0.5, 1.25, 2.0])
    np.testing.assert_array_equal(c, [[1, 2, 3], [4, 5, 6], [-3, -2, -1]])


def test_read_float_radius_first_with_extra_properties(uos, tmp_path):
    p = tmp_path / "hand2.ply"
    p.write_text(
        "ply\nformat ascii 1.0\n"
        "element vertex 2\n"
        "property float radius\n"
        "property uchar red\n"
        "property uchar green\n"
        "property double x\n"
        "property double y\n"
        "property double z\n"
        "property float nx\n"
        "end_header\n"
        "0.25 1 2 10.5 20.5 30.5 0\n"
        "4 3 4 -1 -2 -3 1\n"
    )
    c, r = uos.read_spheres(str(p))
    np.testing.assert_array_equal(r, [0.25, 4.0])
    np.testing.assert_array_equal(c, [[10.5, 20.5, 30.5], [-1, -2, -3]])


def _ascii_ply(path, rows, radius=True):
    props = "property float x\nproperty float y\nproperty float z\n" + ("property float radius\n" if radius else "")
    body = "".join(" ".join(str(x) for x in row) + "\n" for row in rows)
    path.write_text(f"ply\nformat ascii 1.0\nelement vertex {len(rows)}\n{props}end_header\n{body}")


def _binary_ply(path, rows):
    rows = np.asarray(rows, dtype="<f4")
    header = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(rows)}\n"
              "property float x\nproperty float y\nproperty float z\nproperty float radius\nend_header\n")
    path.write_bytes(header.encode() + rows.tobytes())


@pytest.mark.parametrize(
    "case, words",
    [
        ("missing", ["no such file"]),
        ("no_radius", ["radius"]),
        ("negative", ["negative"]),
        ("nan_ascii", ["line 10", "nan", "not a finite number"]),
        ("nan_binary", ["NaN"]),
        ("inf_binary", ["infinite"]),
        ("garbage", []),
    ],
)
def test_read_errors_name_the_file(uos, tmp_path, case, words):
    p = tmp_path / f"{case}.ply"
    if case == "no_radius":
        _ascii_ply(p, [(0, 0, 0), (1, 1, 1)], radius=False)
    elif case == "negative":
        _ascii_ply(p, [(0, 0, 0, 1), (1, 1, 1, -1)])
    elif case == "nan_ascii":
        _ascii_ply(p, [(0, 0, 0, 1), ("nan", 1, 1, 1)])
    elif case == "nan_binary":
        _binary_ply(p, [(0, 0, 0, 1), (1, 1, 1, np.nan)])
    elif case == "inf_binary":
        _binary_ply(p, [(0, np.inf, 0, 1), (1, 1, 1, 2)])
    elif case == "garbage":
        p.write_bytes(b"\x00\x01garbage, not a ply file\n" * 20)
    with pytest.raises(uos.UosError) as e:
        uos.read_spheres(str(p))
    msg = str(e.value)
    assert str(p) in msg
    for w in words:
        assert w in msg, msg


def test_failed_write_into_missing_directory(uos, tmp_path, spheres):
    c, r = spheres
    target = tmp_path / "no" / "such" / "dir" / "out.ply"
    with pytest.raises(uos.UosError) as e:
        uos.write_spheres(str(target), c, r)
    assert str(target) in str(e.value)
    assert not target.exists()
    assert not (tmp_path / "no").exists()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("bad", ["short_radii", "radii_2d", "centers_2col"])
def test_failed_write_keeps_old_file(uos, tmp_path, spheres, bad):
    c, r = spheres
    p = tmp_path / "old.ply"
    uos.write_spheres(str(p), c[:5], r[:5])
    before = p.read_bytes()
    stat = os.stat(p)
    if bad == "short_radii":
        args = (c, r[:-1])
    elif bad == "radii_2d":
        args = (c, r[:, None])
    else:
        args = (c[:, :2], r)
    with pytest.raises(uos.UosError):
        uos.write_spheres(str(p), *args)
    assert p.read_bytes() == before
    assert os.stat(p).st_mtime_ns == stat.st_mtime_ns
    assert sorted(x.name for x in tmp_path.iterdir()) == ["old.ply"]


def test_write_replaces_existing_file(uos, tmp_path, spheres):
    c, r = spheres
    p = tmp_path / "s.ply"
    uos.write_spheres(str(p), c, r)
    uos.write_spheres(str(p), c[:3], r[:3])
    c2, r2 = uos.read_spheres(str(p))
    assert len(r2) == 3
    assert sorted(x.name for x in tmp_path.iterdir()) == ["s.ply"]


def test_convert_result_round_trip(uos, tmp_path):
    import shapes
    v, f = shapes.box()
    res = uos.convert_mesh(v, f, resolution=16)
    p = tmp_path / "cube.ply"
    uos.write_spheres(str(p), res.centers, res.radii)
    c, r = uos.read_spheres(str(p))
    assert len(r) == len(res.radii)
    np.testing.assert_allclose(r, res.radii, rtol=1e-6)
    np.testing.assert_allclose(c, res.centers, rtol=1e-6, atol=1e-7)


# -- what fuzzing found in the sphere reader (issue 14) -----------------------------------


def test_property_before_any_element_is_an_error_not_a_crash(uos, tmp_path):
    p = tmp_path / "early.ply"
    p.write_text("ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nproperty float y\nend_header\n0 0\n")
    with pytest.raises(uos.UosError, match=r"early\.ply: line 3 .*a property before any element"):
        uos.read_spheres(str(p))


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
def test_integer_coordinates_are_read_as_numbers(uos, tmp_path, fmt):
    # x int, y uchar, z short, radius ushort: a valid PLY (CGAL's reader crashed on it).
    rows = [(-3, 7, -2, 5), (100000, 255, 300, 65535)]
    p = tmp_path / f"ints_{fmt}.ply"
    header = (f"ply\nformat {fmt} 1.0\nelement vertex {len(rows)}\nproperty int x\nproperty uchar y\n"
              "property short z\nproperty ushort radius\nend_header\n")
    if fmt == "ascii":
        p.write_text(header + "".join(" ".join(map(str, r)) + "\n" for r in rows))
    else:
        order = "<" if fmt.endswith("little_endian") else ">"
        dtype = np.dtype([("x", order + "i4"), ("y", "u1"), ("z", order + "i2"), ("r", order + "u2")])
        p.write_bytes(header.encode() + np.array(rows, dtype=dtype).tobytes())
    c, r = uos.read_spheres(str(p))
    np.testing.assert_array_equal(c, [[-3, 7, -2], [100000, 255, 300]])
    np.testing.assert_array_equal(r, [5, 65535])


def test_elements_before_the_vertices_are_skipped_lists_included(uos, tmp_path):
    p = tmp_path / "faces_first.ply"
    header = ("ply\nformat binary_little_endian 1.0\nelement face 2\nproperty list uchar int vertex_indices\n"
              "element vertex 1\nproperty double x\nproperty double y\nproperty double z\nproperty float radius\n"
              "end_header\n")
    faces = bytes([3]) + np.array([0, 1, 2], "<i4").tobytes() + bytes([4]) + np.array([0, 1, 2, 3], "<i4").tobytes()
    vertex = np.array([1.5, -2.5, 3.25], "<f8").tobytes() + np.array([0.5], "<f4").tobytes()
    p.write_bytes(header.encode() + faces + vertex)
    c, r = uos.read_spheres(str(p))
    np.testing.assert_array_equal(c, [[1.5, -2.5, 3.25]])
    np.testing.assert_array_equal(r, [0.5])


@pytest.mark.parametrize("missing", ["x", "z", "radius"])
def test_a_missing_coordinate_is_an_error_not_zero(uos, tmp_path, missing):
    props = [n for n in ("x", "y", "z", "radius") if n != missing]
    p = tmp_path / f"no_{missing}.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 1\n" + "".join(f"property float {n}\n" for n in props)
                 + "end_header\n" + " ".join("1" for _ in props) + "\n")
    with pytest.raises(uos.UosError, match=rf"no_{missing}\.ply: .*no '{missing}' property"):
        uos.read_spheres(str(p))


@pytest.mark.parametrize("count", ["2000000000", "18446744073709551615"])
def test_a_count_the_file_cannot_hold_is_refused_before_allocating(uos, tmp_path, count):
    p = tmp_path / "claims.ply"
    p.write_bytes(f"ply\nformat binary_little_endian 1.0\nelement vertex {count}\nproperty float x\n"
                  "property float y\nproperty float z\nproperty float radius\nend_header\n".encode()
                  + np.zeros(8, "<f4").tobytes())
    with pytest.raises(uos.UosError, match=r"claims\.ply: the header declares .* more than its 32 bytes"):
        uos.read_spheres(str(p))


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian"])
def test_a_body_shorter_than_its_count_is_an_error(uos, tmp_path, fmt):
    p = tmp_path / f"short_{fmt}.ply"
    header = (f"ply\nformat {fmt} 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
              "property float radius\nend_header\n")
    if fmt == "ascii":
        p.write_text(header + "0 0 0 1\n1 1 1 1\n")
    else:
        p.write_bytes(header.encode() + np.ones(10, "<f4").tobytes())
    with pytest.raises(uos.UosError, match=r"short_.*(ends before the 3 vertex elements|more than its)"):
        uos.read_spheres(str(p))
