"""`uos robot`: a URDF's links as conservative sphere sets within one budget, run as a subprocess.

The robot is examples/robot_spheres.py's (README's table is its figures): three links with CGAL meshes (one scaled anisotropically, one
visual-only), a box link, a capsule link and a root without geometry, each joint offset and
rotated. The outputs are read back with independent parsers (ElementTree, PyYAML, json) and
checked against the geometry placed by forward kinematics computed here from the URDF.
"""
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import REPO

sys.path.insert(0, str(REPO / "examples"))
from robot_spheres import URDF, extract_meshes, write_robot  # noqa: E402  the example writes the test robot

BUDGET = 20
TOL = 1e-9  # of a link's diagonal: rounding only (meshes are held exactly up to worst_gap, and
# primitives are fitted as polyhedra circumscribed about them)


GEOMETRY_LINKS = ("base", "upper", "fore", "tool", "tip")


def run(cli, *args, timeout=60):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def robot_meshes(tmp_path_factory):
    """The robot's CGAL meshes, extracted from the data tarball; a missing one fails, never skips."""
    try:
        return extract_meshes(tmp_path_factory.mktemp("robot_meshes"))
    except FileNotFoundError as e:
        pytest.fail(str(e))


def read_off(path):
    words = []
    for line in path.read_text().splitlines():
        words += line.split("#")[0].split()
    assert words[0] == "OFF"
    nv, nf = int(words[1]), int(words[2])
    v = np.array(words[4:4 + 3 * nv], dtype=float).reshape(nv, 3)
    f = np.array(words[4 + 3 * nv:4 + 3 * nv + 4 * nf], dtype=int).reshape(nf, 4)
    assert np.all(f[:, 0] == 3)
    return v, f[:, 1:]


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def origin_matrix(element):
    """4x4 of an element's <origin> (identity without one)."""
    m = np.eye(4)
    o = element.find("origin")
    if o is not None:
        m[:3, :3] = rpy_matrix(*map(float, o.get("rpy", "0 0 0").split()))
        m[:3, 3] = list(map(float, o.get("xyz", "0 0 0").split()))
    return m


def world_poses(robot):
    """Forward kinematics at q = 0 from the URDF's joints."""
    parent = {j.find("child").get("link"): (j.find("parent").get("link"), origin_matrix(j))
              for j in robot.findall("joint")}
    poses = {}

    def pose(link):
        if link not in poses:
            poses[link] = np.eye(4) if link not in parent else pose(parent[link][0]) @ parent[link][1]
        return poses[link]

    for link in robot.findall("link"):
        pose(link.get("name"))
    return poses


def capsule_samples(radius, length, n, rng):
    """Points on a capsule's surface along z (area-weighted between the tube and the caps)."""
    tube, caps = 2 * np.pi * radius * length, 4 * np.pi * radius ** 2
    k = int(n * tube / (tube + caps))
    t = rng.uniform(0, 2 * np.pi, k)
    a = np.c_[radius * np.cos(t), radius * np.sin(t), rng.uniform(-length / 2, length / 2, k)]
    d = rng.normal(size=(n - k, 3))
    d = radius * d / np.linalg.norm(d, axis=1)[:, None]
    d[:, 2] += np.sign(d[:, 2]) * length / 2
    return np.r_[a, d]


def box_samples(size, n, rng):
    size = np.asarray(size)
    p = rng.uniform(-0.5, 0.5, (n, 3)) * size
    axis = rng.choice(3, n, p=[size[1] * size[2], size[0] * size[2], size[0] * size[1]] / np.sum(
        [size[1] * size[2], size[0] * size[2], size[0] * size[1]]))
    p[np.arange(n), axis] = np.where(rng.random(n) < 0.5, -0.5, 0.5) * size[axis]
    return p


def mesh_samples(v, f, n, rng):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    t = rng.choice(len(f), n, p=area / area.sum())
    x, y = rng.random(n), rng.random(n)
    flip = x + y > 1
    x[flip], y[flip] = 1 - x[flip], 1 - y[flip]
    return a[t] + x[:, None] * (b[t] - a[t]) + y[:, None] * (c[t] - a[t])


def link_samples(link, urdf_dir, n, rng):
    """Samples of a link's geometry (collision, else visual) in the link frame: the
    primitives' exact surfaces, the meshes' triangles scaled, each placed by its origin."""
    elements = link.findall("collision") or link.findall("visual")
    out = []
    for e in elements:
        g = e.find("geometry")[0]
        if g.tag == "box":
            p = box_samples(list(map(float, g.get("size").split())), n, rng)
        elif g.tag == "capsule":
            p = capsule_samples(float(g.get("radius")), float(g.get("length")), n, rng)
        else:
            name = g.get("filename").split("/")[-1]
            v, f = read_off(urdf_dir.parent / "meshes" / name)
            p = mesh_samples(v * np.array(list(map(float, g.get("scale", "1 1 1").split()))), f, n, rng)
        m = origin_matrix(e)
        out.append(p @ m[:3, :3].T + m[:3, 3])
    return np.concatenate(out)


def worst_outside(points, centers, radii):
    d = np.linalg.norm(points[:, None, :] - centers[None, :, :], axis=2) - radii[None, :]
    return float(d.min(axis=1).max())


def transformed(points, m):
    return points @ m[:3, :3].T + m[:3, 3]


@pytest.fixture(scope="module")
def robot_run(cli, tmp_path_factory):
    """examples/robot_spheres.py (README's "For robots" table) writes the robot and runs `uos robot`
    on it, with options passed through to the CLI (a missing CGAL mesh makes it fail, never skip)."""
    out = tmp_path_factory.mktemp("robot")
    env = dict(os.environ, UOS_BUILD_DIR=str(Path(cli).parent.parent))
    proc = subprocess.run([sys.executable, str(REPO / "examples" / "robot_spheres.py"), "--budget", str(BUDGET),
                           "--out", str(out), "--", "--link-budget", "tip=2", "--resolution", "24"],
                          capture_output=True, text=True, timeout=600, env=env)
    files = {ext: out / f"clibot_spheres.{ext}" for ext in ("urdf", "yml", "xml", "json")}
    return proc, out / "clibot_description" / "urdf" / "clibot.urdf", files


def test_robot_runs_and_prints_a_table(robot_run):
    proc, urdf, files = robot_run
    assert proc.returncode == 0, proc.stderr
    for f in files.values():
        assert f.is_file(), f
        assert f"wrote {f}" in proc.stdout
    assert urdf.read_text() == URDF  # the example wrote the robot the tests read
    lines = [line for line in proc.stdout.splitlines() if not line.startswith("$ ")]
    assert lines[0].split()[:2] == ["link", "spheres"]
    rows = {line.split()[0]: line for line in lines[1:] if line.split()}
    for name in GEOMETRY_LINKS:
        assert name in rows, proc.stdout
        assert " m (" in rows[name] and "%)" in rows[name], rows[name]
    assert "no geometry" in rows["world"]
    assert rows["total"].split()[1] == str(BUDGET)
    assert "tip: fit" in proc.stderr  # progress per link on stderr


def test_budget_met_exactly(robot_run):
    proc, _, files = robot_run
    assert proc.returncode == 0, proc.stderr
    spheres = yaml.safe_load(files["yml"].read_text())["collision_spheres"]
    counts = {name: len(spheres.get(name) or []) for name in GEOMETRY_LINKS}
    assert sum(counts.values()) == BUDGET
    assert min(counts.values()) >= 1
    assert counts["tip"] == 2
    assert not spheres.get("world")
    for name in GEOMETRY_LINKS:
        for s in spheres[name]:
            assert len(s["center"]) == 3 and s["radius"] > 0


def test_json_links_and_frames(robot_run):
    proc, urdf, files = robot_run
    assert proc.returncode == 0, proc.stderr
    data = json.loads(files["json"].read_text())
    links = {l["name"]: l for l in data["links"]}
    assert set(links) == {"world", *GEOMETRY_LINKS}
    # The JSON's origins chain to the same world poses as the URDF's joints.
    robot = ET.parse(urdf).getroot()
    poses = world_poses(robot)
    for name, l in links.items():
        chain = np.array(l["origin"], dtype=float).reshape(4, 4)
        parent = l["parent"]
        while parent:
            chain = np.array(links[parent]["origin"], dtype=float).reshape(4, 4) @ chain
            parent = links[parent]["parent"]
        np.testing.assert_allclose(chain, poses[name], atol=1e-9, err_msg=name)


def test_containment_per_link_in_the_world(robot_run):
    """Each link's spheres, placed by forward kinematics at q = 0, contain independent dense
    samples of its world-placed geometry up to its worst gap plus TOL of its diagonal; placed
    by the parent's pose instead, they do not."""
    proc, urdf, files = robot_run
    assert proc.returncode == 0, proc.stderr
    data = {l["name"]: l for l in json.loads(files["json"].read_text())["links"]}
    robot = ET.parse(urdf).getroot()
    poses = world_poses(robot)
    rng = np.random.default_rng(7)
    for link in robot.findall("link"):
        name = link.get("name")
        if name not in GEOMETRY_LINKS:
            continue
        l = data[name]
        c = np.array([s["center"] for s in l["spheres"]], dtype=float)
        r = np.array([s["radius"] for s in l["spheres"]], dtype=float)
        local = link_samples(link, urdf.parent, 20000, rng)
        world = transformed(local, poses[name])
        tol = TOL * l["diagonal"]
        worst = worst_outside(world, transformed(c, poses[name]), r)
        assert worst <= l["worst_gap"] + tol, (name, worst, l["worst_gap"], tol)
        parent_pose = poses[l["parent"]]
        assert worst_outside(world, transformed(c, parent_pose), r) > l["worst_gap"] + 0.05 * l["diagonal"], name


def test_urdf_has_spheres_as_collisions_and_keeps_visuals(robot_run):
    proc, _, files = robot_run
    assert proc.returncode == 0, proc.stderr
    robot = ET.parse(files["urdf"]).getroot()
    assert robot.get("name") == "clibot"
    counts = {}
    for link in robot.findall("link"):
        collisions = link.findall("collision")
        for c in collisions:
            assert c.find("geometry/sphere") is not None
            assert float(c.find("geometry/sphere").get("radius")) > 0
        counts[link.get("name")] = len(collisions)
    assert sum(counts.values()) == BUDGET and counts["tip"] == 2 and counts["world"] == 0
    visuals = {l.get("name"): l.find("visual/geometry") for l in robot.findall("link")}
    assert visuals["base"].find("box") is not None
    assert visuals["tool"].find("mesh").get("filename") == "../meshes/elephant.off"
    assert len(robot.findall("joint")) == 5


# Bad input: one clear error naming the file or link, a non-zero exit, no output written.

def expect_error(cli, tmp_path, urdf, *extra, names):
    out = tmp_path / "bad.yaml"
    proc = run(cli, "robot", urdf, "-o", out, "--budget", 10, "-q", *extra)
    assert proc.returncode != 0
    assert names in proc.stderr, proc.stderr
    assert proc.stderr.count("error") == 1, proc.stderr
    assert not out.exists()
    assert not list(tmp_path.glob(".bad.yaml*"))


def test_missing_urdf(cli, tmp_path):
    expect_error(cli, tmp_path, tmp_path / "none.urdf", names=str(tmp_path / "none.urdf"))


def test_malformed_urdf(cli, tmp_path, robot_meshes):
    urdf = write_robot(tmp_path, robot_meshes, URDF[: len(URDF) // 2])
    expect_error(cli, tmp_path, urdf, names=str(urdf))


def test_missing_mesh(cli, tmp_path, robot_meshes):
    urdf = write_robot(tmp_path, robot_meshes, URDF.replace("knot1.off", "gone.off"))
    expect_error(cli, tmp_path, urdf, names="'fore'")
    proc = run(cli, "robot", urdf, "-o", tmp_path / "x.json", "--budget", 10)
    assert "gone.off" in proc.stderr


def test_unknown_link_budget(cli, tmp_path, robot_meshes):
    urdf = write_robot(tmp_path, robot_meshes)
    expect_error(cli, tmp_path, urdf, "--link-budget", "elbow_link=3", names="'elbow_link'")


def test_budget_below_link_count(cli, tmp_path, robot_meshes):
    urdf = write_robot(tmp_path, robot_meshes)
    # -o takes one value: the URDF may follow it.
    proc = run(cli, "robot", "-o", tmp_path / "x.json", urdf, "--budget", 4, "-q")
    assert proc.returncode != 0 and "too small" in proc.stderr, proc.stderr
    assert not (tmp_path / "x.json").exists()


def test_bad_output_extension_before_work(cli, tmp_path, robot_meshes):
    urdf = write_robot(tmp_path, robot_meshes)
    proc = run(cli, "robot", urdf, "-o", tmp_path / "ok.json", "-o", tmp_path / "s.ply", "--budget", 10, "-q",
               timeout=10)
    assert proc.returncode != 0 and "s.ply" in proc.stderr
    assert not (tmp_path / "ok.json").exists()


def test_a_budget_over_a_links_candidates_names_the_link_and_what_to_change(cli, tmp_path):
    """A share of the budget the link's dense spheres cannot give (even at 4 x --resolution)
    is refused naming the link, its share and the options to change."""
    urdf = tmp_path / "box.urdf"
    urdf.write_text('<robot name="r"><link name="plate"><collision><geometry><box size="0.4 0.2 0.1"/>'
                    '</geometry></collision></link></robot>')
    out = tmp_path / "x.json"
    proc = run(cli, "robot", urdf, "-o", out, "--budget", 100000, "--resolution", 4, "-q")
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.count("\n") == 1 and "link 'plate'" in proc.stderr, proc.stderr
    assert "its share of the budget, 100000 spheres, is more than the" in proc.stderr, proc.stderr
    assert "at resolution 16" in proc.stderr and "--resolution" in proc.stderr, proc.stderr
    assert not out.exists()
