"""The uos command-line tool, run as a subprocess."""
import struct
import subprocess

import numpy as np
import pytest

import shapes

RES = 48


def run(cli, *args, timeout=60):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=timeout)


def test_help(cli):
    out = run(cli, "--help")
    assert out.returncode == 0, out.stderr
    assert "convert" in out.stdout


def test_convert_help(cli):
    out = run(cli, "convert", "--help")
    assert out.returncode == 0, out.stderr
    for opt in ("--voxel-size", "--resolution", "--min-radius", "--grid", "--threshold",
                "--inside", "--source", "--memory-limit", "--ascii", "--output"):
        assert opt in out.stdout, opt


def test_no_subcommand_is_an_error(cli):
    out = run(cli)
    assert out.returncode != 0


@pytest.fixture(scope="module")
def bunny_cli(cli, cgal_meshes, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "out.ply"
    proc = run(cli, "convert", cgal_meshes / "bunny00.off", "-o", out, "--resolution", RES)
    return proc, out


def test_convert_bunny(uos, bunny_cli):
    proc, out = bunny_cli
    assert proc.returncode == 0, proc.stderr
    assert out.is_file()
    assert not out.with_name(out.name + ".part").exists()
    c, r = uos.read_spheres(str(out))
    assert c.shape == (len(r), 3) and len(r) > 1000
    assert np.all(r > 0)
    assert out.read_bytes().startswith(b"ply\nformat binary_little_endian 1.0\n")


def test_convert_bunny_progress_on_stderr(bunny_cli):
    proc, out = bunny_cli
    err = proc.stderr
    assert "37706 vertices" in err
    for stage in ("mesh to level set", "delaunay", "classify"):
        assert any(stage in line and "done" in line for line in err.splitlines()), stage
    assert f"wrote {out}" in err
    assert "error" not in err
    assert proc.stdout == ""


def test_convert_bunny_matches_module(uos, bunny, bunny_cli):
    proc, out = bunny_cli
    c, r = uos.read_spheres(str(out))
    ref = uos.convert_mesh(*bunny, resolution=RES)
    assert len(r) == len(ref.radii)
    np.testing.assert_allclose(r, ref.radii, rtol=1e-6)
    np.testing.assert_allclose(c, ref.centers, rtol=1e-6, atol=1e-6)
    assert f"{ref.boundary_point_count} boundary points -> {len(ref.radii)} spheres" in proc.stderr


def test_convert_quiet_ascii_min_radius(uos, cli, tmp_path):
    v, f = shapes.box()
    mesh = tmp_path / "cube.off"
    mesh.write_text("OFF\n%d %d 0\n" % (len(v), len(f))
                    + "".join("%r %r %r\n" % tuple(p) for p in v)
                    + "".join("3 %d %d %d\n" % tuple(t) for t in f))
    out = tmp_path / "cube.ply"
    proc = run(cli, "convert", mesh, "-o", out, "--voxel-size", 1 / 32, "--min-radius", 0.2, "--ascii", "-q")
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert out.read_bytes().startswith(b"ply\nformat ascii 1.0\n")
    c, r = uos.read_spheres(str(out))
    ref = uos.convert_mesh(v, f, voxel_size=1 / 32, min_radius=0.2)
    assert len(r) == len(ref.radii) and np.all(r >= 0.2 * (1 - 1e-6))
    np.testing.assert_allclose(r, ref.radii, rtol=1e-6)


def test_convert_vdb(uos, cli, tmp_path):
    v, f = shapes.box()
    vdb = tmp_path / "cube.vdb"
    uos.mesh_to_vdb(str(vdb), v, f, voxel_size=1 / 24)
    out = tmp_path / "cube.ply"
    proc = run(cli, "convert", vdb, "-o", out)
    assert proc.returncode == 0, proc.stderr
    assert "grid 'surface'" in proc.stderr
    c, r = uos.read_spheres(str(out))
    ref = uos.convert_vdb(str(vdb))
    np.testing.assert_allclose(r, ref.radii, rtol=1e-6)


def test_open_mesh_by_the_level_set_is_flagged(cli, cgal_meshes, tmp_path):
    # An open box (one face missing) by --source volume: the tool either converts it with a
    # "not closed" warning or refuses it with a "not closed" error; it never stays silent.
    src = cgal_meshes / "cube-ouvert.off"
    out = tmp_path / "open.ply"
    proc = run(cli, "convert", src, "-o", out, "--resolution", 32, "--source", "volume", "-q")
    lines = proc.stderr.splitlines()
    if proc.returncode == 0:
        assert any(l.startswith("warning: ") and "not closed" in l for l in lines), proc.stderr
        assert out.is_file()
    else:
        assert len(lines) == 1 and lines[0].startswith("uos: error:"), proc.stderr
        assert str(src) in lines[0] and "not closed" in lines[0]
        assert not out.exists()


# ---------------------------------------------------------------------------------------
# Failures: one "uos: error:" line naming the input, non-zero exit, output untouched.

def _nan_stl(path):
    # A closed tetrahedron as binary STL (a triangle soup: each triangle lists its corners),
    # where one corner of one triangle is (1, 0, NaN) instead of (1, 0, 0).
    a, b, c, d = (0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)
    tris = [(a, c, b), (a, (1, 0, float("nan")), d), (a, d, c), (b, c, d)]
    with open(path, "wb") as fh:
        fh.write(b"\0" * 80 + struct.pack("<I", len(tris)))
        for t in tris:
            fh.write(struct.pack("<12fH", 0, 0, 0, *t[0], *t[1], *t[2], 0))


def _make_input(name, tmp_path, cgal_meshes, uos):
    """(input path, extra args) for a failure case."""
    bunny = cgal_meshes / "bunny00.off"
    if name == "missing":
        return tmp_path / "missing.off", []
    if name == "empty_off":
        p = tmp_path / "empty.off"
        p.write_text("OFF\n0 0 0\n")
        return p, []
    if name == "garbage_off":
        p = tmp_path / "garbage.off"
        p.write_bytes(bytes(range(256)) * 8)
        return p, []
    if name == "text_garbage_obj":
        p = tmp_path / "garbage.obj"
        p.write_text("this is not\na mesh at all\n")
        return p, []
    if name == "unsupported_xyz":
        p = tmp_path / "points.xyz"
        p.write_text("0 0 0\n1 0 0\n0 1 0\n0 0 1\n")
        return p, []
    if name == "vdb_without_grid":
        p = tmp_path / "cube.vdb"
        v, f = shapes.box()
        uos.mesh_to_vdb(str(p), v, f, voxel_size=0.1)
        return p, ["--grid", "nope"]
    if name == "vdb_threshold_out_of_range":
        p = tmp_path / "fog.vdb"
        sdf, _ = shapes.sphere_sdf(16, radius=5.0)
        uos.dense_to_vdb(str(p), (sdf < 0).astype(np.float32))
        return p, ["--threshold", "3"]
    if name == "nan_off":
        p = tmp_path / "nan.off"
        p.write_text("OFF\n4 4 0\n0 0 0\nnan 0 0\n0 1 0\n0 0 1\n"
                     "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
        return p, []
    if name == "nan_stl":
        p = tmp_path / "nan.stl"
        _nan_stl(p)
        return p, ["--resolution", "24"]
    if name == "nan_ply":
        p = tmp_path / "nan.ply"
        verts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [np.nan, 0, 1]], "<f4")
        faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
        header = ("ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
                  "property float y\nproperty float z\nelement face 4\n"
                  "property list uchar int vertex_indices\nend_header\n")
        p.write_bytes(header.encode() + verts.tobytes()
                      + b"".join(struct.pack("<B3i", 3, *t) for t in faces))
        return p, []
    if name == "memory_limit":
        return bunny, ["--voxel-size", "1e-6"]
    if name == "index_out_of_range_off":
        p = tmp_path / "oob.off"
        p.write_text("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 9\n")
        return p, []
    raise AssertionError(name)


FAILURES = {
    # name: words the error line must hold besides the input path
    "missing": ["no such file"],
    "empty_off": ["empty"],
    "garbage_off": [],
    "text_garbage_obj": [],
    "unsupported_xyz": [".xyz"],
    "vdb_without_grid": ["nope", "surface"],
    "vdb_threshold_out_of_range": ["cross the threshold"],
    "nan_off": [],
    "nan_stl": ["NaN"],
    "nan_ply": ["NaN"],
    "memory_limit": ["memory limit"],
    "index_out_of_range_off": [],
}


def _check_failure(proc, input_path, words, quiet):
    assert proc.returncode != 0, (proc.returncode, proc.stderr)
    assert proc.returncode < 128 and proc.returncode > 0  # an error exit, not a signal
    lines = proc.stderr.splitlines()
    errors = [l for l in lines if l.startswith("uos: error:")]
    assert len(errors) == 1, proc.stderr
    assert lines[-1] == errors[0], proc.stderr
    if quiet:
        assert lines == errors, proc.stderr
    assert str(input_path) in errors[0], errors[0]
    for w in words:
        assert w in errors[0], (w, errors[0])
    assert "Traceback" not in proc.stderr and "terminate called" not in proc.stderr


@pytest.mark.parametrize("quiet", [False, True], ids=["verbose", "quiet"])
@pytest.mark.parametrize("name", list(FAILURES))
def test_failure_leaves_no_output(uos, cli, cgal_meshes, tmp_path, name, quiet):
    src, extra = _make_input(name, tmp_path, cgal_meshes, uos)
    out = tmp_path / "out" / "spheres.ply"
    out.parent.mkdir()
    args = ["convert", src, "-o", out, *extra] + (["-q"] if quiet else [])
    proc = run(cli, *args)
    _check_failure(proc, src, FAILURES[name], quiet)
    assert list(out.parent.iterdir()) == []  # neither the file nor a partial one


@pytest.mark.parametrize("name", list(FAILURES))
def test_failure_keeps_existing_output(uos, cli, cgal_meshes, tmp_path, name):
    src, extra = _make_input(name, tmp_path, cgal_meshes, uos)
    out = tmp_path / "out" / "spheres.ply"
    out.parent.mkdir()
    uos.write_spheres(str(out), np.array([[1.0, 2.0, 3.0]]), np.array([0.5]))
    before = out.read_bytes()
    proc = run(cli, "convert", src, "-o", out, *extra, "-q")
    _check_failure(proc, src, FAILURES[name], True)
    assert out.read_bytes() == before
    assert [p.name for p in out.parent.iterdir()] == ["spheres.ply"]


def test_voxel_size_with_resolution_is_a_usage_error(cli, cgal_meshes, tmp_path):
    out = tmp_path / "out.ply"
    out.write_bytes(b"old")
    proc = run(cli, "convert", cgal_meshes / "knot1.off", "-o", out,
               "--voxel-size", "0.01", "--resolution", "32")
    assert proc.returncode != 0
    assert "--voxel-size" in proc.stderr and "--resolution" in proc.stderr
    assert out.read_bytes() == b"old"
    out.unlink()
    proc = run(cli, "convert", cgal_meshes / "knot1.off", "-o", out,
               "--voxel-size", "0.01", "--resolution", "32")
    assert proc.returncode != 0
    assert not out.exists()


@pytest.mark.parametrize("args", [
    ["--inside", "sideways"],
    ["--source", "bogus"],
    ["--verification", "sideways"],
    ["--resolution", "many"],
])
def test_bad_option_values_are_usage_errors(cli, cgal_meshes, tmp_path, args):
    out = tmp_path / "out.ply"
    proc = run(cli, "convert", cgal_meshes / "knot1.off", "-o", out, *args)
    assert proc.returncode != 0
    assert args[0] in proc.stderr or args[1] in proc.stderr
    assert not out.exists()


def test_missing_output_option(cli, cgal_meshes):
    proc = run(cli, "convert", cgal_meshes / "knot1.off")
    assert proc.returncode != 0
    assert "--output" in proc.stderr


def test_unwritable_output_names_the_output(cli, cgal_meshes, tmp_path):
    out = tmp_path / "no" / "dir" / "out.ply"
    proc = run(cli, "convert", cgal_meshes / "knot1.off", "-o", out, "--resolution", 24, "-q")
    assert proc.returncode == 1
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("uos: error:") and str(out) in lines[0]
    assert not (tmp_path / "no").exists()


@pytest.mark.parametrize("args, words", [
    (["bogus"], "unknown command 'bogus' (see uos --help)"),
    (["convert", "in.off", "-o", "x.ply", "--resolution", "abc"], "--resolution = abc (see uos convert --help)"),
    (["simplify", "s.ply", "-o", "y.ply", "--tolerance", "-1"], "--tolerance: must be >= 0, got -1"),
    (["stats", "s.ply", "--bins", "abc"], "--bins: 'abc' is not a whole number (see uos stats --help)"),
    (["stats", "s.ply", "--bins", "0"], "--bins: must be 1 to 1000, got 0"),
    (["mesh", "s.ply", "-o", "m.obj", "--voxel-size", "inf"], "--voxel-size: 'inf' is not a finite number"),
    (["morph", "a.ply", "b.ply", "-o", "mo", "--frames", "1.5"], "--frames: '1.5' is not a whole number"),
    (["convert", "in.off"], "--output is required (see uos convert --help)"),
])
def test_bad_arguments_are_one_line_naming_the_option(cli, tmp_path, args, words):
    """Argument errors read like every other error: one line, 'uos: error: ', the option and
    value, where the help is; exit code 2 (a usage error, as uos batch), before any file is read."""
    proc = subprocess.run([cli, *args], capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert proc.stderr.startswith("uos: error: ") and proc.stderr.count("\n") == 1, proc.stderr
    assert words in proc.stderr, proc.stderr
    assert "e+308" not in proc.stderr and "179769" not in proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_stats_measures_against_the_mesh_before_printing(cli, uos, tmp_path):
    """A --mesh error is the command's only output, naming the mesh (the figures used to be
    printed first); a flat mesh's IoU error names it too."""
    spheres = tmp_path / "s.ply"
    uos.write_spheres(str(spheres), np.array([[0.0, 0, 0], [0.5, 0, 0]]), np.array([0.4, 0.3]))
    flat = tmp_path / "flat.off"
    flat.write_text("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n")  # closed, no volume
    cube = tmp_path / "cube.off"
    v, f = shapes.box()
    cube.write_text(f"OFF\n{len(v)} {len(f)} 0\n" + "".join(" ".join(map(str, p)) + "\n" for p in v)
                    + "".join("3 " + " ".join(map(str, t)) + "\n" for t in f))
    for mesh in (tmp_path / "missing.off", flat):
        proc = subprocess.run([cli, "stats", spheres, "--mesh", mesh], capture_output=True, text=True, timeout=60)
        assert proc.returncode == 1 and proc.stdout == "", (proc.stdout, proc.stderr)
        assert proc.stderr.startswith(f"uos: error: {mesh}") and proc.stderr.count("\n") == 1, proc.stderr
    proc = subprocess.run([cli, "stats", spheres, "--mesh", cube], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and "volume IoU" in proc.stdout and proc.stdout.startswith("file:"), proc.stderr
    empty = tmp_path / "empty.ply"
    uos.write_spheres(str(empty), np.zeros((0, 3)), np.zeros(0))
    proc = subprocess.run([cli, "stats", empty, "--mesh", cube], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1 and "holds no spheres" in proc.stderr and proc.stdout == ""
