"""uos match and uos morph, run as subprocesses."""
import subprocess

import numpy as np
import pytest


def run(cli, *args, timeout=120):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=timeout)


def _rotation(angle, axis):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


@pytest.fixture(scope="module")
def sphere_files(uos, cgal_meshes, tmp_path_factory):
    """hand (A), A under a known similarity (B), and the knot, as sphere files of ~120 spheres."""
    folder = tmp_path_factory.mktemp("match")
    files = {}
    for name in ("hand", "knot1"):
        v, t = uos.read_mesh(str(cgal_meshes / f"{name}.off"))[:2]
        dense = uos.convert_mesh(v, t, resolution=48)
        fit = uos.fit_spheres(dense.centers, dense.radii, v, t, 120)
        files[name] = (fit.centers, fit.radii)
    truth = np.eye(4)
    truth[:3, :3] = 1.5 * _rotation(0.8, (1, 2, 0.5))
    truth[:3, 3] = (3.0, -2.0, 1.0)
    c, r = files["hand"]
    files["moved"] = (c @ truth[:3, :3].T + truth[:3, 3], 1.5 * r)
    paths = {}
    for key, (c, r) in files.items():
        paths[key] = folder / f"{key}.ply"
        uos.write_spheres(str(paths[key]), c, r)
    return paths, files, truth


def _matrix(stdout):
    rows = [line.split() for line in stdout.splitlines() if len(line.split()) == 4]
    return np.array(rows[-4:], dtype=float)


def test_match_prints_distance_and_the_registration_matrix(cli, sphere_files, tmp_path):
    paths, files, truth = sphere_files
    pairs = tmp_path / "pairs.csv"
    out = run(cli, "match", paths["hand"], paths["moved"], "--pairs", pairs)
    assert out.returncode == 0, out.stderr
    distance = float(out.stdout.split("shape distance")[1].split()[0])
    assert distance < 1e-6
    assert np.allclose(_matrix(out.stdout), truth, atol=1e-4)
    rows = np.loadtxt(pairs, delimiter=",", skiprows=1)
    assert rows.shape == (120, 3)
    assert np.array_equal(rows[:, 0], rows[:, 1])  # an exact copy pairs each sphere with itself


def test_match_of_three_files_prints_a_symmetric_matrix(cli, sphere_files):
    paths, _, _ = sphere_files
    out = run(cli, "match", paths["hand"], paths["moved"], paths["knot1"])
    assert out.returncode == 0, out.stderr
    rows = [line.split()[1:] for line in out.stdout.splitlines()[1:]]
    d = np.array(rows, dtype=float)
    assert d.shape == (3, 3)
    assert np.allclose(d, d.T, atol=1e-6) and np.allclose(np.diag(d), 0)
    assert d[0, 1] < 1e-6 < d[0, 2]


def test_morph_writes_frames_from_a_to_b(uos, cli, sphere_files, tmp_path):
    paths, files, _ = sphere_files
    folder = tmp_path / "frames"
    out = run(cli, "morph", paths["hand"], paths["knot1"], "--frames", 5, "-o", folder, "--path", "arc", "-q")
    assert out.returncode == 0, out.stderr
    frames = sorted(folder.glob("frame_*.ply"))
    assert [f.name for f in frames] == [f"frame_{k:04d}.ply" for k in range(5)]
    first = uos.read_spheres(str(frames[0]))
    last = uos.read_spheres(str(frames[-1]))
    for (c, r), key in ((first[:2], "hand"), (last[:2], "knot1")):
        # The same spheres (a sphere with several partners repeats), up to float32 files.
        got = np.column_stack([c, r])
        want = np.column_stack(files[key])
        gap = np.abs(got[:, None, :] - want[None, :, :]).max(axis=2)
        assert gap.min(axis=1).max() < 1e-5 and gap.min(axis=0).max() < 1e-5, key
    module = uos.build_morph([files["hand"], files["knot1"]], path="arc")
    mid_c, mid_r = module.interpolate(0.5)
    c, r = uos.read_spheres(str(frames[2]))[:2]
    assert np.allclose(c, mid_c, atol=1e-5) and np.allclose(r, mid_r, atol=1e-5)


@pytest.mark.parametrize("args, words", [
    (["match", "MISSING"], ["at least", "INPUTS"]),
    (["match", "{hand}", "{knot1}", "--weights", "2", "1", "1"], ["weights"]),
    (["match", "{hand}", "{knot1}", "--register", "bent"], ["--register"]),
    (["morph", "{hand}", "{knot1}", "--frames", "1", "-o", "{tmp}/f"], ["--frames"]),
    (["morph", "{hand}", "{knot1}", "--frames", "3"], ["--output"]),
])
def test_bad_arguments_are_clear_errors(cli, sphere_files, tmp_path, args, words):
    paths, _, _ = sphere_files
    args = [a.format(hand=paths["hand"], knot1=paths["knot1"], tmp=tmp_path) for a in args]
    out = run(cli, *args)
    assert out.returncode != 0
    assert any(w in out.stderr for w in words), out.stderr
    assert not (tmp_path / "f").exists()


def test_missing_file_is_named_and_nothing_is_written(cli, sphere_files, tmp_path):
    paths, _, _ = sphere_files
    folder = tmp_path / "frames"
    out = run(cli, "morph", paths["hand"], tmp_path / "nope.ply", "--frames", 3, "-o", folder)
    assert out.returncode == 1
    assert "nope.ply" in out.stderr
    assert not folder.exists()


def test_example_match_shapes_runs(tmp_path):
    """examples/match_shapes.py runs: the noisy hand is the hand's nearest, and it writes its files."""
    import os
    import sys
    from conftest import PYTHON_DIR, REPO
    env = dict(os.environ, PYTHONPATH=str(PYTHON_DIR))
    proc = subprocess.run([sys.executable, str(REPO / "examples" / "match_shapes.py"), "--count", "60",
                           "--out", str(tmp_path)], capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    hand_row = next(l for l in proc.stdout.splitlines()
                    if l.strip().startswith("hand ") and l.split()[1][0].isdigit())
    d = [float(x) for x in hand_row.split()[1:]]
    assert d[0] == 0 and d[3] < min(d[1], d[2])  # noisy hand closest, then bunny / knot
    assert len(list(tmp_path.glob("morph_*.ply"))) == 24
    assert len(list(tmp_path.glob("*.ply"))) == 28


def test_morph_refuses_a_folder_that_holds_frames(cli, sphere_files, tmp_path):
    paths, _, _ = sphere_files
    folder = tmp_path / "frames"
    assert run(cli, "morph", paths["hand"], paths["knot1"], "--frames", 3, "-o", folder, "-q").returncode == 0
    before = {f.name: f.read_bytes() for f in folder.iterdir()}
    out = run(cli, "morph", paths["hand"], paths["moved"], "--frames", 2, "-o", folder, "-q")
    assert out.returncode == 1 and "already holds frames" in out.stderr
    assert {f.name: f.read_bytes() for f in folder.iterdir()} == before
    assert not list(tmp_path.glob(".*part"))
