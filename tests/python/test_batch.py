"""`uos batch` (native/python/uos_batch.py): every mesh of a folder converted on a Dask
LocalCluster of 2 workers and in the local process pool, with a CSV report, failures that do not
stop the batch, per-file timeouts and reruns that skip what is up to date."""

import csv
import os
import subprocess
import sys

import pytest

from conftest import PYTHON_DIR, extract_cgal_meshes

# 20 small closed CGAL meshes (triangles and quads) that convert in well under a second each
# at the test's resolution.
BATCH_MESHES = (
    "tetrahedron.off", "cube.off", "octahedron.off", "icosahedron.off", "pyramid.off", "star.off",
    "cross.off", "tripod.off", "3torus.off", "torus_quad.off", "sphere.off", "ellipsoid.off", "pipe.off",
    "dragknob.off", "geosphere.off", "joint.off", "blob-closed.off", "mpi.off", "u.off",
    "double-torus-example.off")
BROKEN = ("truncated.off", "garbage.obj")
RESOLUTION = "24"


def make_folder(root):
    """IN_DIR: the 20 meshes (a few in a subfolder) and the two broken files."""
    folder = root / "meshes"
    (folder / "more").mkdir(parents=True)
    extract_cgal_meshes(BATCH_MESHES, folder)
    for name in BATCH_MESHES[15:]:  # a subfolder: outputs keep the relative paths
        os.replace(folder / name, folder / "more" / name)
    text = (folder / "sphere.off").read_text()
    (folder / "truncated.off").write_text(text[: len(text) // 3])  # the counts promise more
    (folder / "garbage.obj").write_text("v 0 0 0\nthis is not a mesh\nf 1 2 99\n")
    return folder


def relative(name):
    return f"more/{name}" if name in BATCH_MESHES[15:] else name


def read_report(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows and list(rows[0]) == ["file", "status", "spheres", "seconds", "error"]
    return {r["file"]: r for r in rows}


def run_batch(cli, *args, timeout=240):
    return subprocess.run([cli, "batch", *map(str, args)], capture_output=True, text=True, timeout=timeout)


def output_of(out, name):
    return out / (os.path.splitext(relative(name))[0] + ".ply")


@pytest.fixture(scope="module")
def cluster():
    """A Dask LocalCluster of 2 single-threaded worker processes that import uos from the build."""
    import distributed  # Debian's python3-distributed; missing is a failure, not a skip
    # The workers are spawned with this process's sys.path (conftest put the build's module
    # folder on it), not $PYTHONPATH.
    assert str(PYTHON_DIR) in sys.path
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as c:
        yield c


def test_cluster_batch_reports_every_file_and_reruns_skip_what_is_up_to_date(cli, uos, cluster, tmp_path):
    folder, out = make_folder(tmp_path), tmp_path / "spheres"
    address = cluster.scheduler_address
    proc = run_batch(cli, folder, "-o", out, "--scheduler", address, "--resolution", RESOLUTION)
    assert proc.returncode == 1, proc.stderr[-3000:]  # two files failed
    rows = read_report(out / "batch_report.csv")
    assert len(rows) == 22
    for name in BATCH_MESHES:
        row = rows[relative(name)]
        assert row["status"] == "ok", row
        centers, radii = uos.read_spheres(str(output_of(out, name)))
        assert int(row["spheres"]) == len(radii) > 0
        assert float(row["seconds"]) > 0 and row["error"] == ""
    for name in BROKEN:
        row = rows[name]
        assert row["status"] == "failed" and name in row["error"], row
        assert not output_of(out, name).exists()
    assert "[22/22]" in proc.stderr and "FAILED" in proc.stderr
    assert not [p for p in out.rglob("*") if p.name.endswith(".tmp")]  # nothing half-written

    # A rerun skips the 20 without rewriting them; the broken two are tried again.
    stamps = {name: output_of(out, name).stat().st_mtime_ns for name in BATCH_MESHES}
    proc = run_batch(cli, folder, "-o", out, "--scheduler", address, "--resolution", RESOLUTION)
    assert proc.returncode == 1, proc.stderr[-3000:]
    again = read_report(out / "batch_report.csv")
    assert len(again) == 22
    assert all(again[relative(n)]["status"] == "skipped" for n in BATCH_MESHES)
    assert all(again[relative(n)]["spheres"] == rows[relative(n)]["spheres"] for n in BATCH_MESHES)
    assert {again[n]["status"] for n in BROKEN} == {"failed"}
    assert stamps == {name: output_of(out, name).stat().st_mtime_ns for name in BATCH_MESHES}

    # A newer input is redone, and only that one.
    touched = "cube.off"
    later = output_of(out, touched).stat().st_mtime + 10
    os.utime(folder / touched, (later, later))
    proc = run_batch(cli, folder, "-o", out, "--scheduler", address, "--resolution", RESOLUTION, "--quiet")
    assert proc.returncode == 1 and proc.stderr == "", proc.stderr[-3000:]
    third = read_report(out / "batch_report.csv")
    assert third[touched]["status"] == "ok"
    assert [n for n in BATCH_MESHES if third[relative(n)]["status"] != "skipped"] == [touched]
    assert output_of(out, touched).stat().st_mtime_ns != stamps[touched]


def test_timeout_stops_one_file_and_the_batch_goes_on(cli, uos, cluster, tmp_path):
    # The winding route at a low resolution: ~1.3 s for bunny00's 75,000 triangles, under 0.1 s
    # for a tetrahedron.
    folder = tmp_path / "in"
    folder.mkdir()
    extract_cgal_meshes(("tetrahedron.off", "bunny00.off"), folder)
    out = tmp_path / "out"
    proc = run_batch(cli, folder, "-o", out, "--scheduler", cluster.scheduler_address, "--resolution", RESOLUTION,
                     "--source", "winding", "--timeout", "0.6")
    assert proc.returncode == 1, proc.stderr[-3000:]
    rows = read_report(out / "batch_report.csv")
    bunny = rows["bunny00.off"]
    assert bunny["status"] == "timeout" and "bunny00.off" in bunny["error"] and "--timeout" in bunny["error"], bunny
    assert not (out / "bunny00.ply").exists()
    assert rows["tetrahedron.off"]["status"] == "ok" and (out / "tetrahedron.ply").exists()
    assert "TIMEOUT" in proc.stderr


def test_local_pool_fits_and_writes_the_report_where_asked(cli, uos, tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    extract_cgal_meshes(("cube.off", "octahedron.off", "sphere.off"), folder)
    out, report = tmp_path / "out", tmp_path / "report.csv"
    proc = run_batch(cli, folder, "-o", out, "--workers", "2", "--resolution", RESOLUTION, "--fit", "8",
                     "--report", report)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows = read_report(report)
    assert set(rows) == {"cube.off", "octahedron.off", "sphere.off"}
    for name, row in rows.items():
        assert row["status"] == "ok"
        assert len(uos.read_spheres(str(out / name.replace(".off", ".ply")))[1]) == int(row["spheres"]) == 8
    assert not (out / "batch_report.csv").exists()
    # --force redoes what a rerun would skip.
    proc = run_batch(cli, folder, "-o", out, "--workers", "2", "--resolution", RESOLUTION, "--fit", "8",
                     "--report", report, "--force", "--quiet")
    assert proc.returncode == 0 and {r["status"] for r in read_report(report).values()} == {"ok"}


def test_module_entry_point_same_stem_outputs_and_point_clouds(uos, tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    extract_cgal_meshes(("cube.off",), folder)
    v, t = uos.read_mesh(str(folder / "cube.off"))
    with open(folder / "cube.obj", "w") as f:  # the same stem: both keep their extension
        f.write("".join(f"v {a} {b} {c}\n" for a, b, c in v) + "".join(f"f {a+1} {b+1} {c+1}\n" for a, b, c in t))
    uos.write_point_cloud(str(folder / "scan.ply"), uos.RangeScan(v, v - v.mean(axis=0)))  # not a mesh
    (folder / "notes.txt").write_text("not an input\n")
    env = dict(os.environ, PYTHONPATH=str(PYTHON_DIR))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "uos_batch", str(folder), "-o", str(out), "--workers", "1",
                           "--resolution", RESOLUTION], capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 1, proc.stderr[-3000:]
    rows = read_report(out / "batch_report.csv")
    assert set(rows) == {"cube.off", "cube.obj", "scan.ply"}
    assert rows["cube.off"]["status"] == rows["cube.obj"]["status"] == "ok"
    assert (out / "cube.off.ply").exists() and (out / "cube.obj.ply").exists()
    assert rows["scan.ply"]["status"] == "failed" and "point-cloud PLY" in rows["scan.ply"]["error"]
    assert not (out / "scan.ply").exists()


def test_help_and_bad_arguments_are_one_clear_error(cli, tmp_path):
    proc = run_batch(cli, "--help")
    assert proc.returncode == 0
    for option in ("--workers", "--scheduler", "--timeout", "--fit", "--conservative", "--force", "--report"):
        assert option in proc.stdout
    assert "usage: uos batch" in proc.stdout
    assert "batch" in subprocess.run([cli, "--help"], capture_output=True, text=True).stdout

    missing = tmp_path / "nowhere"
    proc = run_batch(cli, missing, "-o", tmp_path / "out")
    assert proc.returncode == 2 and str(missing) in proc.stderr and "no such folder" in proc.stderr
    assert not (tmp_path / "out").exists()  # nothing made for a bad command

    folder = tmp_path / "in"
    folder.mkdir()
    proc = run_batch(cli, folder, "-o", folder)
    assert proc.returncode == 2 and "must not be IN_DIR" in proc.stderr

    proc = run_batch(cli, folder, "-o", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:1", timeout=60)
    assert proc.returncode == 2 and "cannot reach the Dask scheduler at tcp://127.0.0.1:1" in proc.stderr
    assert not (tmp_path / "out").exists()
    proc = run_batch(cli, folder, "-o", tmp_path / "out", "--scheduler", "nonsense", timeout=60)
    assert proc.returncode == 2 and "not a scheduler address" in proc.stderr
    proc = run_batch(cli, folder, "-o", tmp_path / "out", "--conservative")
    assert proc.returncode == 2 and "--conservative needs --fit" in proc.stderr
    proc = run_batch(cli, folder, "-o", tmp_path / "out", "--source", "scan")
    assert proc.returncode == 2 and "not a mesh route" in proc.stderr
    # Values the library would refuse for every file are refused once, before any file.
    for args, words in [(["--timeout", "nan"], "--timeout"), (["--timeout", "inf"], "--timeout"),
                        (["--resolution", "1"], "--resolution: at least 2"),
                        (["--voxel-size", "inf"], "--voxel-size"), (["--min-radius", "-1"], "--min-radius"),
                        (["--min-radius", "nan"], "--min-radius"), (["--memory-limit", "0"], "--memory-limit"),
                        (["--memory-limit", "nan"], "--memory-limit"),
                        (["--report", folder / "a.off"], "must end in .csv or .txt"),
                        (["--report", tmp_path / "out" / "a.ply"], "must end in .csv or .txt"),
                        (["--report", tmp_path / "nodir" / "r.csv"], "folder")]:
        proc = run_batch(cli, folder, "-o", tmp_path / "out", *args)
        assert proc.returncode == 2 and words in proc.stderr, (args, proc.stderr)
        assert proc.stderr.count("\n") == 1 and "Errno" not in proc.stderr, proc.stderr
    assert not (tmp_path / "out").exists()
    # A report in OUT_DIR, which the batch makes first, is fine.
    proc = run_batch(cli, folder, "-o", tmp_path / "out", "--report", tmp_path / "out" / "r.csv")
    assert "folder" not in proc.stderr and (tmp_path / "out" / "r.csv").exists(), proc.stderr


FAKE_UOS = '''
import os
import numpy as np
def mesh_file_extensions(): return [".off"]
def routes(): return [("auto", "")]
def is_point_cloud_ply(path): return False
def read_mesh(path):
    if "crash" in path:
        os._exit(3)  # what a segfault or the out-of-memory killer does to the worker
    return np.zeros((4, 3)), np.zeros((4, 3), dtype=np.uint32)
class _Result: pass
def convert_mesh(vertices, triangles, progress=None, **options):
    r = _Result()
    r.centers, r.radii = np.zeros((3, 3)), np.ones(3)
    return r
def write_spheres(path, centers, radii, ascii=False):
    with open(path, "w") as f:
        f.write(f"ply\\nformat ascii 1.0\\nelement vertex {len(radii)}\\nend_header\\n")
'''


def test_a_worker_process_that_dies_fails_only_its_own_file(tmp_path):
    fake = tmp_path / "fake"
    fake.mkdir()
    (fake / "uos.py").write_text(FAKE_UOS)  # a module whose read_mesh kills the process
    folder = tmp_path / "in"
    folder.mkdir()
    for name in ("a", "b", "crash", "c", "d"):
        (folder / f"{name}.off").write_text("OFF\n")
    env = dict(os.environ, PYTHONPATH=f"{fake}{os.pathsep}{PYTHON_DIR}")
    proc = subprocess.run([sys.executable, "-m", "uos_batch", str(folder), "-o", str(tmp_path / "out"),
                           "--workers", "2"], capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 1, proc.stderr[-3000:]
    rows = read_report(tmp_path / "out" / "batch_report.csv")
    assert {f: r["status"] for f, r in rows.items()} == {
        "a.off": "ok", "b.off": "ok", "c.off": "ok", "d.off": "ok", "crash.off": "failed"}
    assert "crash.off" in rows["crash.off"]["error"] and "died" in rows["crash.off"]["error"]
