"""How output files are written (issue 14): a unique temporary file renamed into place, links
followed, non-regular and read-only files refused, modes kept, extensions checked before any
work; for the CLI and the module's writers. Files on disk are checked byte for byte, mode and
link-ness."""
import os
import re
import resource
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest

import shapes
from conftest import PYTHON_DIR

TEMP = re.compile(r"^\.(?P<name>.+)\.uos-[A-Za-z0-9]{6}\.tmp$")


def run(cli, *args, timeout=60, preexec_fn=None):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          preexec_fn=preexec_fn)


def snapshot(path):
    """(bytes or link target, mode bits, is a link) of @path, without following a link."""
    st = os.lstat(path)
    if stat.S_ISLNK(st.st_mode):
        return os.readlink(path), stat.S_IMODE(st.st_mode), True
    data = path.read_bytes() if stat.S_ISREG(st.st_mode) else None
    return data, stat.S_IMODE(st.st_mode), False


def names(folder):
    return sorted(p.name for p in folder.iterdir())


@pytest.fixture
def spheres_in(uos, tmp_path):
    """A folder `in/` holding s.ply (300 small spheres, about 5 kB); returns its path."""
    rng = np.random.default_rng(7)
    src = tmp_path / "in" / "s.ply"
    src.parent.mkdir()
    uos.write_spheres(str(src), rng.random((300, 3)) * 10, rng.random(300) * 0.2 + 0.05)
    return src


def simplify(cli, src, out, **kw):
    """`uos simplify` keeping every sphere: quick, and the output is as large as the input."""
    return run(cli, "simplify", src, "-o", out, "--sphericity", 1, "--keep-redundant", "-q", **kw)


def assert_error(proc, *words):
    assert proc.returncode == 1, (proc.returncode, proc.stdout, proc.stderr)
    assert proc.stderr.startswith("uos: error: "), proc.stderr
    for w in words:
        assert w in proc.stderr, (w, proc.stderr)


# --- the temporary file ------------------------------------------------------------------

def test_a_successful_write_leaves_only_the_output(cli, uos, spheres_in, tmp_path):
    out = tmp_path / "out.ply"
    proc = simplify(cli, spheres_in, out)
    assert proc.returncode == 0, proc.stderr
    assert names(tmp_path) == ["in", "out.ply"]
    assert len(uos.read_spheres(str(out))[1]) == 300
    # Replacing an existing file leaves nothing else either.
    assert simplify(cli, spheres_in, out).returncode == 0
    assert names(tmp_path) == ["in", "out.ply"]


def test_a_users_own_part_file_is_not_touched(cli, uos, spheres_in, tmp_path):
    out = tmp_path / "out.ply"
    part = tmp_path / "out.ply.part"
    part.write_bytes(b"my notes, not a uos file\n")
    part.chmod(0o600)
    before = snapshot(part)
    proc = simplify(cli, spheres_in, out)
    assert proc.returncode == 0, proc.stderr
    assert snapshot(part) == before
    assert names(tmp_path) == ["in", "out.ply", "out.ply.part"]
    # Nor by the module's writer.
    uos.write_spheres(str(out), np.zeros((1, 3)), np.ones(1))
    assert snapshot(part) == before


def _limit_file_size():
    # A write past 2000 bytes kills the process (SIGXFSZ), as kill -9 would mid-write.
    resource.setrlimit(resource.RLIMIT_FSIZE, (2000, 2000))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def test_a_killed_write_leaves_the_old_file_and_only_a_temporary_file_of_ours(cli, spheres_in, tmp_path):
    out = tmp_path / "out.ply"
    out.write_bytes(b"the old output\n")
    out.chmod(0o640)
    before = snapshot(out)
    proc = simplify(cli, spheres_in, out, preexec_fn=_limit_file_size)
    assert proc.returncode == -signal.SIGXFSZ, (proc.returncode, proc.stderr)
    assert snapshot(out) == before
    assert not (tmp_path / "out.ply.part").exists()
    left = [n for n in names(tmp_path) if n not in ("in", "out.ply")]
    assert len(left) == 1, names(tmp_path)
    m = TEMP.match(left[0])
    assert m and m.group("name") == "out.ply", left  # .out.ply.uos-XXXXXX.tmp: clearly ours
    # The next write is not disturbed by the leftover (and leaves no second one).
    assert simplify(cli, spheres_in, out).returncode == 0
    assert names(tmp_path) == sorted(["in", "out.ply", left[0]])
    assert out.stat().st_size > 2000


def test_two_writes_at_once_use_different_temporary_files(uos, tmp_path):
    import threading
    c, r = np.random.default_rng(3).random((20000, 3)), np.full(20000, 0.01)
    errors = []

    def write():
        try:
            uos.write_spheres(str(tmp_path / "same.ply"), c, r)
        except Exception as e:  # pragma: no cover - the failure is reported below
            errors.append(e)

    threads = [threading.Thread(target=write) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert names(tmp_path) == ["same.ply"]
    assert len(uos.read_spheres(str(tmp_path / "same.ply"))[1]) == 20000


# --- symbolic links ----------------------------------------------------------------------

def test_a_link_is_followed_and_stays_a_link(cli, uos, spheres_in, tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    target = real / "target.ply"
    target.write_bytes(b"old\n")
    target.chmod(0o604)
    link = tmp_path / "link.ply"
    link.symlink_to(os.path.join("real", "target.ply"))  # relative, resolved from the link's folder
    proc = simplify(cli, spheres_in, link)
    assert proc.returncode == 0, proc.stderr
    assert snapshot(link) == ("real/target.ply", 0o777, True)
    assert len(uos.read_spheres(str(target))[1]) == 300
    assert stat.S_IMODE(target.stat().st_mode) == 0o604
    assert names(real) == ["target.ply"] and names(tmp_path) == ["in", "link.ply", "real"]

    # A chain of links, written by the module.
    link2 = tmp_path / "link2.ply"
    link2.symlink_to(link)
    uos.write_spheres(str(link2), np.zeros((2, 3)), np.ones(2))
    assert os.path.islink(link2) and os.path.islink(link)
    assert len(uos.read_spheres(str(target))[1]) == 2
    assert names(real) == ["target.ply"]


def test_a_dangling_link_creates_its_target(cli, uos, spheres_in, tmp_path):
    link = tmp_path / "link.ply"
    link.symlink_to(tmp_path / "new.ply")
    proc = simplify(cli, spheres_in, link)
    assert proc.returncode == 0, proc.stderr
    assert os.path.islink(link)
    assert len(uos.read_spheres(str(tmp_path / "new.ply"))[1]) == 300


def test_a_link_to_a_read_only_file_is_refused(cli, spheres_in, tmp_path):
    target = tmp_path / "target.ply"
    target.write_bytes(b"keep\n")
    target.chmod(0o444)
    link = tmp_path / "link.ply"
    link.symlink_to(target)
    before, link_before = snapshot(target), snapshot(link)
    assert_error(simplify(cli, spheres_in, link), "link.ply (a link to ", "target.ply): the file is read-only")
    assert snapshot(target) == before and snapshot(link) == link_before


# --- files that are not regular ----------------------------------------------------------

def test_a_fifo_is_refused_without_blocking(cli, uos, spheres_in, tmp_path):
    fifo = tmp_path / "pipe.ply"
    os.mkfifo(fifo)
    start = time.monotonic()
    proc = simplify(cli, spheres_in, fifo, timeout=20)  # a blocking open would time out here
    assert_error(proc, "pipe.ply: is a named pipe (FIFO)")
    assert time.monotonic() - start < 10
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    # The module (in a child process: a blocked open would hang this one).
    code = (f"import uos, numpy as np\n"
            f"try:\n    uos.write_spheres({str(fifo)!r}, np.zeros((1, 3)), np.ones(1))\n"
            f"except uos.UosError as e:\n    print(e)\n")
    child = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=20,
                           env={**os.environ, "PYTHONPATH": str(PYTHON_DIR)})
    assert child.returncode == 0, child.stderr
    assert "pipe.ply: is a named pipe (FIFO)" in child.stdout
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert names(tmp_path) == ["in", "pipe.ply"]


def test_a_folder_is_refused(cli, uos, spheres_in, tmp_path):
    folder = tmp_path / "out.ply"
    folder.mkdir()
    (folder / "inside.txt").write_text("x")
    assert_error(simplify(cli, spheres_in, folder), "out.ply: is a folder, not a file")
    assert names(folder) == ["inside.txt"]
    with pytest.raises(uos.UosError, match=r"out\.ply: is a folder, not a file"):
        uos.write_spheres(str(folder), np.zeros((1, 3)), np.ones(1))


def test_dev_null_is_written_in_place(cli, uos, spheres_in, tmp_path):
    # A character device is written through (no temporary file, no rename). First through a
    # link of ours: a build that renamed a file over the device would replace the link here,
    # and stop the test before it could replace /dev/null itself (root may write /dev).
    link = tmp_path / "null.ply"
    link.symlink_to("/dev/null")
    proc = simplify(cli, spheres_in, link)
    assert proc.returncode == 0, proc.stderr
    assert snapshot(link) == ("/dev/null", 0o777, True)
    uos.write_spheres(str(link), np.zeros((1, 3)), np.ones(1))
    assert snapshot(link) == ("/dev/null", 0o777, True)
    assert names(tmp_path) == ["in", "null.ply"]
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    # /dev/null itself: no extension is needed (a sphere file has one format).
    proc = simplify(cli, spheres_in, "/dev/null")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert proc.returncode == 0, proc.stderr
    uos.write_spheres("/dev/null", np.zeros((1, 3)), np.ones(1))
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_dev_null_needs_an_extension_for_a_mesh(cli, spheres_in):
    # A mesh's format comes from the extension, which /dev/null lacks.
    assert_error(run(cli, "mesh", spheres_in, "-o", "/dev/null", "-q"),
                 "/dev/null: the file name has no extension; a mesh file must end in .obj, .off, .ply or .stl")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_failed_write_to_a_device_is_reported(cli, spheres_in, tmp_path):
    full = tmp_path / "full.ply"  # a link of ours (see above): /dev/full fails every write
    full.symlink_to("/dev/full")
    assert_error(simplify(cli, spheres_in, full), f"{full}: writing the sphere file failed")
    assert snapshot(full) == ("/dev/full", 0o777, True)
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


# --- permissions -------------------------------------------------------------------------

def test_a_read_only_file_is_refused_and_unchanged(cli, uos, spheres_in, tmp_path):
    out = tmp_path / "out.ply"
    out.write_bytes(b"precious\n")
    out.chmod(0o444)
    before = snapshot(out)
    assert_error(simplify(cli, spheres_in, out), f"{out}: the file is read-only")
    assert snapshot(out) == before
    with pytest.raises(uos.UosError, match=r"out\.ply: the file is read-only"):
        uos.write_spheres(str(out), np.zeros((1, 3)), np.ones(1))
    assert snapshot(out) == before
    assert names(tmp_path) == ["in", "out.ply"]


@pytest.mark.parametrize("mode", [0o600, 0o640, 0o664, 0o755], ids=oct)
def test_a_replaced_file_keeps_its_mode(cli, spheres_in, tmp_path, mode):
    out = tmp_path / "out.ply"
    out.write_bytes(b"old\n")
    out.chmod(mode)
    proc = simplify(cli, spheres_in, out)
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes() != b"old\n"
    assert stat.S_IMODE(out.stat().st_mode) == mode


@pytest.mark.parametrize("umask", [0o022, 0o027, 0o077], ids=oct)
def test_a_new_file_gets_0666_less_the_umask(cli, spheres_in, tmp_path, umask):
    out = tmp_path / "new.ply"
    proc = simplify(cli, spheres_in, out, preexec_fn=lambda: os.umask(umask))
    assert proc.returncode == 0, proc.stderr
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask


def test_an_output_that_is_an_input_is_refused_and_the_input_kept(cli, uos, spheres_in, tmp_path):
    """Writing over what the command reads (the same name, another spelling or a hard link)
    is refused before any work, for every command that writes; the input stays as it was."""
    mesh = tmp_path / "box.ply"
    vertices, triangles = shapes.box()
    with open(mesh, "w") as f:  # an ascii PLY mesh: the same extension as a sphere file
        f.write(f"ply\nformat ascii 1.0\nelement vertex {len(vertices)}\nproperty double x\nproperty double y\n"
                f"property double z\nelement face {len(triangles)}\nproperty list uchar int vertex_indices\n"
                "end_header\n")
        f.writelines(" ".join(map(str, v)) + "\n" for v in vertices)
        f.writelines("3 " + " ".join(map(str, t)) + "\n" for t in triangles)
    linked = tmp_path / "linked.ply"
    os.link(spheres_in, linked)
    urdf = tmp_path / "r.urdf"
    urdf.write_text('<robot name="r"><link name="a"><collision><geometry><box size="1 1 1"/></geometry>'
                    '</collision></link></robot>')
    cases = [
        (["convert", mesh, "-o", mesh, "--resolution", 8], mesh),
        (["simplify", spheres_in, "-o", spheres_in.parent / ".." / "in" / "s.ply", "--count", 5], spheres_in),
        (["simplify", spheres_in, "-o", linked, "--count", 5], spheres_in),
        (["mesh", spheres_in, "-o", linked], spheres_in),
        (["robot", urdf, "-o", urdf, "--budget", 2], urdf),
        (["match", spheres_in, linked], None),  # two spellings of one file are fine as inputs
    ]
    for args, kept in cases:
        before = {p: snapshot(p) for p in (mesh, spheres_in, urdf)}
        proc = run(cli, *args, "-q") if args[0] != "match" else run(cli, *args)
        if kept is None:
            assert proc.returncode == 0, (args, proc.stderr)
            continue
        assert_error(proc, "is also an input", "write the output to another file")
        assert {p: snapshot(p) for p in before} == before, args
    proc = run(cli, "robot", urdf, "-o", tmp_path / "a.json", "-o", tmp_path / "a.json", "--budget", 2, "-q")
    assert_error(proc, "a.json: given twice with -o")
    assert not (tmp_path / "a.json").exists()


def test_a_missing_folder_is_named(cli, uos, spheres_in, tmp_path):
    out = tmp_path / "nowhere" / "out.ply"
    assert_error(simplify(cli, spheres_in, out), f"{out}: cannot write: the folder {out.parent} does not exist")
    assert not out.parent.exists()


# --- the path itself ---------------------------------------------------------------------

def test_an_empty_path_is_refused(cli, uos, spheres_in, tmp_path):
    assert_error(simplify(cli, spheres_in, ""), "no output file given")
    assert_error(run(cli, "mesh", spheres_in, "-o", "", "-q"), "no output file given")
    with pytest.raises(uos.UosError, match="no output file given"):
        uos.write_spheres("", np.zeros((1, 3)), np.ones(1))
    assert names(tmp_path) == ["in"]


def test_an_unknown_extension_is_refused_before_any_work(cli, cgal_meshes, tmp_path):
    out = tmp_path / "out.txt"
    start = time.monotonic()
    # The bunny at resolution 400 takes far longer than this test allows.
    proc = run(cli, "convert", cgal_meshes / "bunny00.off", "-o", out, "--resolution", 400, timeout=30)
    elapsed = time.monotonic() - start
    assert_error(proc, f'{out}: unknown extension ".txt"; a sphere file must end in .ply')
    assert elapsed < 5, elapsed
    assert "done" not in proc.stderr  # no stage ran
    assert not out.exists() and names(tmp_path) == []


@pytest.mark.parametrize("name, words", [
    ("out.txt", 'unknown extension ".txt"; a sphere file must end in .ply'),
    ("out", "the file name has no extension; a sphere file must end in .ply"),
    ("out.ply.bak", 'unknown extension ".bak"'),
])
def test_simplify_refuses_unknown_extensions(cli, spheres_in, tmp_path, name, words):
    out = tmp_path / name
    assert_error(simplify(cli, spheres_in, out), f"{out}: {words}")
    assert names(tmp_path) == ["in"]


def test_upper_case_extension_is_accepted(cli, uos, spheres_in, tmp_path):
    out = tmp_path / "OUT.PLY"
    assert simplify(cli, spheres_in, out).returncode == 0
    assert len(uos.read_spheres(str(out))[1]) == 300


def test_mesh_lists_its_extensions(cli, spheres_in, tmp_path):
    out = tmp_path / "out.txt"
    assert_error(run(cli, "mesh", spheres_in, "-o", out, "-q"),
                 f'{out}: unknown extension ".txt"; a mesh file must end in .obj, .off, .ply or .stl')
    assert names(tmp_path) == ["in"]


def test_mesh_writes_through_a_temporary_file(cli, uos, tmp_path):
    src = tmp_path / "s.ply"
    uos.write_spheres(str(src), np.array([[0.0, 0, 0], [0.5, 0, 0]]), np.array([0.5, 0.4]))
    (tmp_path / ".part-out.off").write_text("a user's file\n")  # the old temporary name
    out = tmp_path / "out.off"
    out.write_text("old\n")
    out.chmod(0o640)
    proc = run(cli, "mesh", src, "-o", out, "-q", "--voxel-size", 0.05)
    assert proc.returncode == 0, proc.stderr
    assert out.read_text().startswith("OFF")
    assert stat.S_IMODE(out.stat().st_mode) == 0o640
    assert (tmp_path / ".part-out.off").read_text() == "a user's file\n"
    assert names(tmp_path) == [".part-out.off", "out.off", "s.ply"]


def test_match_pairs_are_checked_first_and_written_safely(cli, uos, tmp_path):
    a, b = tmp_path / "a.ply", tmp_path / "b.ply"
    c = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    uos.write_spheres(str(a), c, np.full(4, 0.3))
    uos.write_spheres(str(b), c * 1.1, np.full(4, 0.33))
    bad = tmp_path / "pairs.json"
    proc = run(cli, "match", a, b, "--pairs", bad)
    assert_error(proc, f'{bad}: unknown extension ".json"; a CSV file must end in .csv or .txt')
    assert proc.stdout == ""  # refused before any matching
    pairs = tmp_path / "pairs.csv"
    pairs.write_text("old\n")
    pairs.chmod(0o660)
    proc = run(cli, "match", a, b, "--pairs", pairs)
    assert proc.returncode == 0, proc.stderr
    assert pairs.read_text().startswith("a,b,distance\n")
    assert stat.S_IMODE(pairs.stat().st_mode) == 0o660
    assert names(tmp_path) == ["a.ply", "b.ply", "pairs.csv"]


def test_morph_leaves_a_users_part_folder_alone(cli, uos, tmp_path):
    a, b = tmp_path / "a.ply", tmp_path / "b.ply"
    c = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    uos.write_spheres(str(a), c, np.full(3, 0.3))
    uos.write_spheres(str(b), c + 0.5, np.full(3, 0.3))
    mine = tmp_path / ".frames.part"  # the old staging folder's name
    mine.mkdir()
    (mine / "keep.txt").write_text("mine\n")
    proc = run(cli, "morph", a, b, "--frames", 2, "-o", tmp_path / "frames", "-q")
    assert proc.returncode == 0, proc.stderr
    assert (mine / "keep.txt").read_text() == "mine\n"
    assert names(tmp_path) == [".frames.part", "a.ply", "b.ply", "frames"]
    assert names(tmp_path / "frames") == ["frame_0000.ply", "frame_0001.ply"]
    assert_error(run(cli, "morph", a, b, "--frames", 2, "-o", ""), "no output folder given")


# --- the module's writers ----------------------------------------------------------------

def _write_spheres(uos, path):
    uos.write_spheres(path, np.array([[0.0, 0, 0], [1, 0, 0]]), np.array([0.5, 0.25]))


def _write_point_cloud(uos, path):
    p = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    uos.write_point_cloud(path, uos.RangeScan(p, np.tile([0.0, 0, 1], (3, 1))))


def _mesh_to_vdb(uos, path):
    v, f = shapes.box()
    uos.mesh_to_vdb(path, v, f, voxel_size=0.25)


def _dense_to_vdb(uos, path):
    uos.dense_to_vdb(path, np.zeros((4, 4, 4), np.float32))


WRITERS = {
    "write_spheres": (_write_spheres, ".ply", "a sphere file must end in .ply"),
    "write_point_cloud": (_write_point_cloud, ".ply", "a point-cloud file must end in .ply"),
    "mesh_to_vdb": (_mesh_to_vdb, ".vdb", "a VDB file must end in .vdb"),
    "dense_to_vdb": (_dense_to_vdb, ".vdb", "a VDB file must end in .vdb"),
}


@pytest.fixture(params=sorted(WRITERS))
def writer(request, uos):
    write, ext, must = WRITERS[request.param]
    return (lambda path: write(uos, str(path))), ext, must


def test_module_writers_refuse_bad_paths(uos, tmp_path, writer):
    write, ext, must = writer
    with pytest.raises(uos.UosError, match=re.escape(f'out.txt: unknown extension ".txt"; {must}')):
        write(tmp_path / "out.txt")
    with pytest.raises(uos.UosError, match="no output file given"):
        write("")
    ro = tmp_path / ("ro" + ext)
    ro.write_bytes(b"keep\n")
    ro.chmod(0o444)
    before = snapshot(ro)
    with pytest.raises(uos.UosError, match=re.escape(f"{ro}: the file is read-only")):
        write(ro)
    assert snapshot(ro) == before
    folder = tmp_path / ("dir" + ext)
    folder.mkdir()
    with pytest.raises(uos.UosError, match="is a folder, not a file"):
        write(folder)
    assert names(tmp_path) == sorted(["dir" + ext, "ro" + ext])


def test_module_writers_follow_links_keep_modes_and_leave_nothing(uos, tmp_path, writer):
    write, ext, _ = writer
    target = tmp_path / ("target" + ext)
    target.write_bytes(b"old\n")
    target.chmod(0o640)
    part = tmp_path / ("target" + ext + ".part")
    part.write_bytes(b"mine\n")
    link = tmp_path / ("link" + ext)
    link.symlink_to(target.name)
    write(link)
    assert snapshot(link) == (target.name, 0o777, True)
    assert target.read_bytes() != b"old\n" and target.stat().st_size > 50
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert part.read_bytes() == b"mine\n"
    assert names(tmp_path) == sorted([link.name, part.name, target.name])
