"""Mesh files (OFF, OBJ, STL, PLY; glTF, FBX, COLLADA, 3DS through Assimp) as people have
them: what the readers read, and the one clear error (naming the file and the line or
element) for what they refuse. The same files through the CLI give that error and exit 1.
CGAL's own data set is read as CGAL reads it (tests/cpp/io/test_mesh_io.cpp)."""
import os
import struct
import subprocess

import numpy as np
import pytest

# A unit tetrahedron, outward faces.
TET_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
TET_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.uint32)


def _off(vertices=TET_V, faces=TET_F, header=None, extra=""):
    lines = [header or f"OFF\n{len(vertices)} {len(faces)} 0"]
    lines += [" ".join(repr(float(c)) for c in v) for v in vertices]
    lines += [f"{len(f)} " + " ".join(str(int(i)) for i in f) for f in faces]
    return "\n".join(lines) + "\n" + extra


def _read(uos, path, text):
    mode = "wb" if isinstance(text, bytes) else "w"
    with open(path, mode) as f:
        f.write(text)
    return uos.read_mesh(str(path))


def _refused(uos, path, text, *words):
    with pytest.raises(uos.UosError) as e:
        _read(uos, path, text)
    msg = str(e.value)
    assert str(path) in msg, msg
    for w in words:
        assert w in msg, msg
    return msg


def _same_tet(v, t):
    np.testing.assert_array_equal(v, TET_V)
    np.testing.assert_array_equal(t, TET_F)


# ---- OFF


def test_off_reads_counts_on_the_keyword_line_comments_and_colours(uos, tmp_path):
    text = "# made by hand\nCOFF 4 4 6\n" + "\n".join(
        " ".join(str(c) for c in v) + " 255 0 0 255  # a colour" for v in TET_V.astype(int)) + "\n"
    text += "\n".join("3 " + " ".join(map(str, f)) + " 1 0 0" for f in TET_F) + "\n\n# end\n"
    _same_tet(*_read(uos, tmp_path / "c.off", text))


def test_off_polygons_are_fanned_and_homogeneous_coordinates_divided(uos, tmp_path):
    text = "4OFF\n4 1 0\n0 0 0 2\n2 0 0 2\n2 2 0 2\n0 2 0 2\n4 0 1 2 3\n"
    v, t = _read(uos, tmp_path / "h.off", text)
    np.testing.assert_array_equal(v, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    np.testing.assert_array_equal(t, [[0, 1, 2], [0, 2, 3]])


@pytest.mark.parametrize("text,words", [
    (_off(extra="3 0 1 2\n"), ["line 11", "data after the 4 faces"]),
    (_off(header="OFF\n4 5 0"), ["ends after 4 of its 5 faces"]),
    (_off(header="OFF\n5 4 0"), ["ends after 3 of its 4 faces"]),  # a face taken for a vertex
    (_off(faces=[[0, 1]]), ["line 7", "at least 3 corners", "has 2"]),
    (_off(faces=[[0, 1, 9]]), ["line 7", "vertex 9", "4 vertices"]),
    (_off(faces=[[0, 1, -1]]), ["line 7", "vertex -1"]),
    (_off(vertices=[[0, 0, float("nan")], [1, 0, 0], [0, 1, 0], [0, 0, 1]]), ["line 3", "'nan'"]),
    ("OFF\n4 4 0\n0 0\n", ["line 3", "needs x, y and z"]),
    ("OFF\n2000000000 1 0\n0 0 0\n", ["2000000000 vertices", "bytes can hold"]),
    ("OFF\n-1 1 0\n", ["'-1' is not a vertex or face count"]),
    ("OFF BINARY\n", ["binary OFF is not read"]),
    ("PLY\n", ["not an OFF file"]),
    ("", ["empty"]),
    (_off(header="OFF\n4 4"), []),  # the edge count may be left out: read, no error
])
def test_off_refusals(uos, tmp_path, text, words):
    if not words:
        _same_tet(*_read(uos, tmp_path / "ok.off", text))
        return
    _refused(uos, tmp_path / "bad.off", text, *words)


# ---- OBJ


def test_obj_reads_every_face_form_negative_indices_and_continuations(uos, tmp_path):
    text = ("mtllib m.mtl\no tet\n" + "".join(f"v {a} {b} {c} 1.0\n" for a, b, c in TET_V) +
            "vt 0 0\nvn 0 0 1\ng g1\ns off\nusemtl red\n"
            "f 1 3 2\nf 1/1 2/1 \\\n 4/1\nf 1//1 4//1 3//1\nf -3/1/1 -2/1/1 -1/1/1\nl 1 2\np 3\n")
    _same_tet(*_read(uos, tmp_path / "t.obj", text))


@pytest.mark.parametrize("line,words", [
    ("f a b c", ["line 5", "'a' is not a vertex reference"]),
    ("f 1 2", ["line 5", "at least 3 corners", "has 2"]),
    ("f 1 2 0", ["line 5", "'0' is not a vertex reference"]),
    ("f 1 2 5", ["line 5", "'5' refers to vertex 5 but 4 vertices come before this line (OBJ counts from 1)"]),
    ("f 1 2 -5", ["line 5", "'-5' refers to vertex -5 but 4 vertices"]),
    ("v 1 2", ["line 5", "needs x, y and z"]),
    ("v 1 2 1e999", ["line 5", "'1e999' is not a finite number"]),
])
def test_obj_refusals(uos, tmp_path, line, words):
    text = "".join(f"v {a} {b} {c}\n" for a, b, c in TET_V) + line + "\nf 1 3 2\n"
    _refused(uos, tmp_path / "bad.obj", text, *words)


def test_obj_with_no_faces_is_an_empty_mesh_error(uos, tmp_path):
    _refused(uos, tmp_path / "pts.obj", "v 0 0 0\nv 1 0 0\n", "empty")


# ---- STL


def _stl_ascii(faces=TET_F, name="tet"):
    out = [f"solid {name}"]
    for f in faces:
        out += ["  facet normal 0 0 0", "    outer loop"]
        out += [f"      vertex {TET_V[i][0]} {TET_V[i][1]} {TET_V[i][2]}" for i in f]
        out += ["    endloop", "  endfacet"]
    return "\n".join(out) + f"\nendsolid {name}\n"


def _stl_binary(faces=TET_F, header=b"binary tet", count=None, values=None):
    data = header.ljust(80, b" ") + struct.pack("<I", len(faces) if count is None else count)
    for f in faces:
        corners = values if values is not None else [c for i in f for c in TET_V[i]]
        data += struct.pack("<12fH", 0, 0, 0, *corners, 0)
    return data


def _same_tet_unordered(v, t):
    got = sorted(tuple(map(tuple, v[tri])) for tri in t)
    want = sorted(tuple(map(tuple, TET_V[tri])) for tri in TET_F)
    assert got == want
    assert len(v) == 4  # equal corners merged into one vertex


@pytest.mark.parametrize("make", [
    lambda: _stl_ascii(),
    lambda: _stl_ascii(TET_F[:2], "a") + _stl_ascii(TET_F[2:], "b"),  # two solids in one file
    lambda: _stl_binary(),
    lambda: _stl_binary(header=b"solid tet exported as binary"),  # binary files may say "solid"
    lambda: _stl_ascii().upper().replace("SOLID TET", "solid tet"),  # keywords in any case
])
def test_stl_reads_ascii_binary_and_merges_corners(uos, tmp_path, make):
    _same_tet_unordered(*_read(uos, tmp_path / "t.stl", make()))


@pytest.mark.parametrize("make,words", [
    (lambda: _stl_binary(count=5), ["binary STL of 5 triangles is 334 bytes", "is 284"]),
    (lambda: _stl_binary() + b"xx", ["binary STL of 4 triangles"]),
    (lambda: _stl_binary(values=[0, 0, 0, 1, 0, 0, 0, float("nan"), 0]), ["triangle 0", "NaN"]),
    (lambda: _stl_ascii().replace("endloop", "vertex 1 1 1\n endloop", 1).replace("vertex 0.0 0.0 0.0", "vertex 0 0 x", 1),
     ["'x' is not a finite number"]),
    (lambda: _stl_ascii().replace("outer loop", "outer", 1), ["'loop' expected"]),
    (lambda: _stl_ascii().replace("endsolid tet\n", ""), ["ends before 'endsolid'"]),
    (lambda: _stl_ascii() + "garbage\n", ["'solid' expected, not 'garbage'"]),
    (lambda: _stl_ascii().replace("      vertex 0.0 1.0 0.0\n", "", 1), ["at least 3 corners"]),
    (lambda: b"tiny", ["not an STL file"]),
])
def test_stl_refusals(uos, tmp_path, make, words):
    _refused(uos, tmp_path / "bad.stl", make(), *words)


# ---- PLY


def _ply(vtype="float", fmt="ascii", faces=TET_F, vertices=TET_V, extra=b"", index_type="int", vcount=None):
    head = (f"ply\nformat {fmt} 1.0\nelement vertex {len(vertices) if vcount is None else vcount}\n"
            f"property {vtype} x\nproperty {vtype} y\nproperty {vtype} z\n"
            f"element face {len(faces)}\nproperty list uchar {index_type} vertex_indices\nend_header\n").encode()
    if fmt == "ascii":
        body = "".join(" ".join(str(int(c)) if vtype not in ("float", "double") else repr(float(c)) for c in v) + "\n"
                       for v in vertices)
        body += "".join(f"{len(f)} " + " ".join(str(int(i)) for i in f) + "\n" for f in faces)
        return head + body.encode() + extra
    code = {"float": "f", "double": "d", "int": "i", "uchar": "B", "short": "h", "uint": "I"}
    e = "<" if fmt == "binary_little_endian" else ">"
    cast = float if vtype in ("float", "double") else int
    body = b"".join(struct.pack(e + 3 * code[vtype], *map(cast, v)) for v in vertices)
    body += b"".join(struct.pack(e + "B" + len(f) * code[index_type], len(f), *map(int, f)) for f in faces)
    return head + body + extra


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
@pytest.mark.parametrize("vtype", ["int", "uchar", "short", "float", "double"])
def test_ply_reads_any_numeric_type(uos, tmp_path, fmt, vtype):
    # Integer coordinates crashed CGAL's reader (issue 14, cause 2).
    _same_tet(*_read(uos, tmp_path / "t.ply", _ply(vtype, fmt, index_type="uint" if vtype == "short" else "int")))


@pytest.mark.parametrize("make,words", [
    (lambda: _ply(extra=b"3 0 1 2\n"), ["data after the elements"]),
    (lambda: _ply(fmt="binary_little_endian", extra=b"\0\0"), ["2 bytes after the elements"]),
    (lambda: _ply(faces=[[0, 1, 7]]), ["face 0", "vertex 7"]),
    (lambda: _ply(faces=[[0, 1]]), ["face 0", "at least 3 corners"]),
    (lambda: _ply(vcount=3), ["line 13", "more values than the 1 properties of a face"]),  # a vertex read as a face
    (lambda: _ply(vcount=2000000000), ["2000000000 vertex elements", "bytes of data can hold"]),
    (lambda: _ply().replace(b"element face 4\nproperty list uchar int vertex_indices\n", b""), ["no faces"]),
    (lambda: b"ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nend_header\n", ["a property before any element"]),
])
def test_ply_refusals(uos, tmp_path, make, words):
    _refused(uos, tmp_path / "bad.ply", make(), *words)


# ---- the CLI says the same, exits 1 and writes nothing


@pytest.mark.parametrize("name,text", [
    ("bad.off", _off(extra="3 0 1 2\n")),
    ("bad.obj", "v 0 0 0\nf a b c\n"),
    ("bad.stl", b"tiny"),
    ("bad.ply", b"ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nend_header\n"),
])
def test_cli_reports_the_file_and_writes_nothing(cli, tmp_path, name, text):
    src = tmp_path / name
    src.write_bytes(text if isinstance(text, bytes) else text.encode())
    out = tmp_path / "out.ply"
    r = subprocess.run([str(cli), "convert", str(src), "-o", str(out)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1, r.stderr
    lines = [l for l in r.stderr.splitlines() if l.strip()]
    assert any(str(src) in l for l in lines), r.stderr
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


def test_text_encodings(uos, tmp_path):
    obj = "".join(f"v {a} {b} {c}\n" for a, b, c in TET_V) + "".join(f"f {a+1} {b+1} {c+1}\n" for a, b, c in TET_F)
    _same_tet(*_read(uos, tmp_path / "bom.obj", b"\xef\xbb\xbf" + obj.encode()))  # a UTF-8 mark is skipped
    _refused(uos, tmp_path / "u16.obj", obj.encode("utf-16"), "UTF-16")  # Assimp's box_UTF16BE.obj


# Scene formats through Assimp (Debian's assimp-testmodels): the CLI converts them as it
# converts an OFF, and a broken one is one line naming the file, with nothing written.
ASSIMP = "/usr/share/assimp/models"


@pytest.mark.parametrize("model", ["glTF2/BoxTextured-glTF-Binary/BoxTextured.glb",
                                   "glTF2/BoxTextured-glTF/BoxTextured.gltf",
                                   "FBX/phong_cube.fbx", "Collada/duck.dae", "3DS/fels.3ds"])
def test_cli_converts_scene_formats(uos, cli, tmp_path, model):
    path = f"{ASSIMP}/{model}"
    assert os.path.exists(path), f"{path} missing: install assimp-testmodels"
    out = tmp_path / "spheres.ply"
    proc = subprocess.run([cli, "convert", path, "-o", str(out), "--resolution", "32", "--quiet"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    centers, radii = uos.read_spheres(str(out))
    v, _ = uos.read_mesh(path)
    lo, hi = v.min(axis=0), v.max(axis=0)
    assert len(radii) > 0
    # The spheres lie in the model's box, in the file's units (metres for FBX and COLLADA).
    slack = 0.05 * np.linalg.norm(hi - lo)
    assert np.all(centers >= lo - slack) and np.all(centers <= hi + slack)
    assert radii.max() < np.linalg.norm(hi - lo)


def test_cli_broken_scene_file_is_one_line(cli, tmp_path):
    glb = open(f"{ASSIMP}/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb", "rb").read()
    bad = tmp_path / "cut.glb"
    bad.write_bytes(glb[: len(glb) // 3])
    out = tmp_path / "spheres.ply"
    proc = subprocess.run([cli, "convert", str(bad), "-o", str(out)], capture_output=True, text=True)
    assert proc.returncode == 1
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and str(bad) in lines[0] and "not a readable mesh file" in lines[0], proc.stderr
    assert not out.exists()


def test_mesh_file_extensions_lists_the_scene_formats(uos):
    assert uos.mesh_file_extensions() == [".obj", ".off", ".ply", ".stl", ".gltf", ".glb", ".fbx", ".dae", ".3ds"]
