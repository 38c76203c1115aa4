"""uos.write_link_spheres: the sphere sets of a tree of links as URDF, cuRobo YAML, MJCF and
JSON, read back with the standard library (json, xml.etree) and a small YAML reader."""
import json
import math
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest


def rotation(axis, angle):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    x, y, z = axis
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def pose(t, axis, angle):
    m = np.eye(4)
    m[:3, :3] = rotation(axis, angle)
    m[:3, 3] = t
    return m


def tree():
    """base (root) -> arm (revolute about z, limited) -> tool (fixed, no spheres)."""
    return [
        {"name": "base", "origin": pose([0.5, -0.25, 1.0], [1, 2, 3], 0.3),
         "centers": np.array([[0.1, 0.2, 1 / 3], [-1e-7, 0.0, 2.5]]), "radii": np.array([0.05, 1 / 7]),
         "worst_gap": 0.001, "worst_protrusion": 0.002, "diagonal": 1.25},
        {"name": "arm", "parent": "base", "origin": pose([0, 0.1, 0.3], [0, 1, 0.5], 1.2),
         "joint": "shoulder", "joint_type": "revolute", "axis": [0, 0, 1], "lower": -1.5, "upper": 2.0,
         "centers": np.array([[0, 0, 0.1], [math.sqrt(2), -0.3, 0.7]]), "radii": np.array([0.1, 0.2])},
        {"name": "tool", "parent": "arm", "origin": pose([0.2, 0, 0], [1, 0, 0], -2.0)},
    ]


def world_of(links):
    """name -> world 4x4 of each link (parents before children in ``links``)."""
    world = {}
    for link in links:
        parent = world.get(link.get("parent", ""), np.eye(4))
        world[link["name"]] = parent @ link.get("origin", np.eye(4))
    return world


def floats(text):
    return [float(v) for v in text.split()]


def rpy_matrix(r, p, y):
    return rotation([0, 0, 1], y) @ rotation([0, 1, 0], p) @ rotation([1, 0, 0], r)


def read_curobo_yaml(text):
    """The collision_spheres of the YAML uos writes ({link: [(center, radius)]}); PyYAML is not
    needed (it is missing from some of the interpreters the tests run under)."""
    lines = [line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    assert lines[0] == "collision_spheres:"
    spheres, link = {}, None
    for line in lines[1:]:
        if m := re.fullmatch(r"  \"?([^\"]+)\"?:", line):
            link = m.group(1)
            spheres[link] = []
        elif m := re.fullmatch(r"    - center: \[([^\]]+)\]", line):
            spheres[link].append([[float(v) for v in m.group(1).split(",")], None])
        elif m := re.fullmatch(r"      radius: (\S+)", line):
            spheres[link][-1][1] = float(m.group(1))
        else:
            raise AssertionError(f"unexpected line {line!r}")
    return spheres


def test_json_round_trip(uos, tmp_path):
    links = tree()
    path = tmp_path / "robot.json"
    uos.write_link_spheres(str(path), links)
    data = json.loads(path.read_text())
    assert [entry["name"] for entry in data["links"]] == ["base", "arm", "tool"]
    for link, entry in zip(links, data["links"]):
        assert entry["parent"] == link.get("parent")
        assert np.array_equal(np.array(entry["origin"]), link["origin"])
        centers = [s["center"] for s in entry["spheres"]]
        radii = [s["radius"] for s in entry["spheres"]]
        assert np.array_equal(np.array(centers).reshape(-1, 3), link.get("centers", np.zeros((0, 3))))
        assert np.array_equal(radii, link.get("radii", []))
    assert data["links"][0]["worst_gap"] == 0.001 and data["links"][0]["diagonal"] == 1.25
    arm = data["links"][1]
    assert (arm["joint"], arm["joint_type"], arm["lower"], arm["upper"]) == ("shoulder", "revolute", -1.5, 2.0)


def test_curobo_yaml_round_trip(uos, tmp_path):
    links = tree()
    path = tmp_path / "robot.yml"
    uos.write_link_spheres(str(path), links)
    text = path.read_text()
    spheres = read_curobo_yaml(text)
    assert set(spheres) == {"base", "arm"}  # the tool has no spheres
    for link in links[:2]:
        got = spheres[link["name"]]
        assert np.array_equal([c for c, _ in got], link["centers"])
        assert np.array_equal([r for _, r in got], link["radii"])
    try:
        import yaml
    except ImportError:
        return
    parsed = yaml.safe_load(text)["collision_spheres"]  # YAML 1.1, as cuRobo reads it
    assert parsed["arm"][1] == {"center": [math.sqrt(2), -0.3, 0.7], "radius": 0.2}
    values = [v for spheres in parsed.values() for s in spheres for v in (*s["center"], s["radius"])]
    assert all(type(v) is float for v in values), values  # "0" or "1e-07" would be an int or a str


def test_new_urdf(uos, tmp_path):
    links = tree()
    path = tmp_path / "robot.urdf"
    uos.write_link_spheres(str(path), links, name="my_robot")
    robot = ET.parse(path).getroot()
    assert robot.tag == "robot" and robot.get("name") == "my_robot"
    for link in links:
        element = robot.find(f"link[@name='{link['name']}']")
        collisions = element.findall("collision")
        assert len(collisions) == len(link.get("radii", []))
        for k, collision in enumerate(collisions):
            assert collision.get("name") == f"sphere_{k}"
            assert floats(collision.find("origin").get("xyz")) == list(link["centers"][k])
            assert float(collision.find("geometry/sphere").get("radius")) == link["radii"][k]
    joints = {j.get("name"): j for j in robot.findall("joint")}
    assert set(joints) == {"shoulder", "tool_joint"}
    shoulder = joints["shoulder"]
    assert shoulder.get("type") == "revolute"
    assert shoulder.find("parent").get("link") == "base" and shoulder.find("child").get("link") == "arm"
    assert floats(shoulder.find("axis").get("xyz")) == [0, 0, 1]
    assert float(shoulder.find("limit").get("lower")) == -1.5 and float(shoulder.find("limit").get("upper")) == 2.0
    for joint, link in ((shoulder, links[1]), (joints["tool_joint"], links[2])):
        origin = joint.find("origin")
        assert np.allclose(floats(origin.get("xyz")), link["origin"][:3, 3], atol=1e-15)
        assert np.allclose(rpy_matrix(*floats(origin.get("rpy"))), link["origin"][:3, :3], atol=1e-12)


def test_source_urdf_keeps_visuals_and_joints(uos, tmp_path):
    source = """<robot name="src">
  <link name="base"><visual><geometry><box size="1 2 3"/></geometry></visual>
    <collision><geometry><box size="1 2 3"/></geometry></collision></link>
  <link name="arm"/><link name="tool"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="1 0 0"/></joint>
  <joint name="j2" type="fixed"><parent link="arm"/><child link="tool"/></joint>
</robot>"""
    path = tmp_path / "out.urdf"
    uos.write_link_spheres(str(path), tree(), source_urdf=source)
    robot = ET.parse(path).getroot()
    assert robot.get("name") == "src"
    base = robot.find("link[@name='base']")
    assert base.find("visual/geometry/box").get("size") == "1 2 3"
    assert [c.find("geometry/sphere") is not None for c in base.findall("collision")] == [True, True]
    assert robot.find("joint[@name='j1']").get("type") == "continuous"
    assert [j.get("name") for j in robot.findall("joint")] == ["j1", "j2"]


def test_mjcf_bodies_compose_to_the_link_frames(uos, tmp_path):
    links = tree()
    path = tmp_path / "robot.xml"
    uos.write_link_spheres(str(path), links, name="model")
    root = ET.parse(path).getroot()
    assert root.tag == "mujoco" and root.get("model") == "model"
    assert root.find("compiler").get("angle") == "radian"
    got = {}

    def walk(element, at):
        for body in element.findall("body"):
            w, x, y, z = floats(body.get("quat"))
            local = np.eye(4)
            local[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                             [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                             [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
            local[:3, 3] = floats(body.get("pos"))
            got[body.get("name")] = (at @ local, body)
            walk(body, at @ local)

    walk(root.find("worldbody"), np.eye(4))
    want = world_of(links)
    assert set(got) == set(want)
    for name, matrix in want.items():
        assert np.allclose(got[name][0], matrix, atol=1e-12), name
    hinge = got["arm"][1].find("joint")
    assert (hinge.get("name"), hinge.get("type"), hinge.get("limited")) == ("shoulder", "hinge", "true")
    assert floats(hinge.get("range")) == [-1.5, 2.0]
    for link in links:
        geoms = got[link["name"]][1].findall("geom")
        assert [floats(g.get("pos")) for g in geoms] == [list(c) for c in link.get("centers", [])]
        assert [float(g.get("size")) for g in geoms] == list(link.get("radii", []))


@pytest.mark.parametrize("change, says", [
    (lambda links: links[2].update(name="arm"), "two links are named 'arm'"),
    (lambda links: links[2].update(parent="elbow"), "parent 'elbow' is not one of the links"),
    (lambda links: links[0].update(parent="tool"), "cycle"),
    (lambda links: links[1]["centers"].__setitem__((0, 0), math.nan), "link 'arm'"),
    (lambda links: links[1].update(origin=2 * np.eye(4)), "origin"),
    (lambda links: links[1].update(color="red"), "unknown key 'color'"),
    (lambda links: links[1].update(joint_type="hinge"), "joint_type must be"),
    (lambda links: links[1].update(radii=np.array([0.1])), "link 'arm'"),
    (lambda links: links[1].update(axis=[0, 1]), "axis must be 3 numbers"),
    (lambda links: links[1].update(axis=[0, 0, 0]), "joint axis is zero"),
])
def test_errors_leave_the_file_alone(uos, tmp_path, change, says):
    path = tmp_path / "keep.json"
    path.write_text("old\n")
    links = tree()
    change(links)
    with pytest.raises(uos.UosError, match=re.escape(says)):
        uos.write_link_spheres(str(path), links)
    assert path.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.json"]


@pytest.mark.parametrize("change, says", [
    (lambda links: links[1].update(name=3), "links[1]: 'name' must be a string, got int"),
    (lambda links: links[1].update(lower="x"), "link 'arm': 'lower' must be a number, got str"),
    (lambda links: links[1].update(worst_gap=[1]), "link 'arm': 'worst_gap' must be a number, got list"),
    (lambda links: links[1].update(parent=1.5), "link 'arm': 'parent' must be a string, got float"),
    (lambda links: links[1].update(centers="abc"), "link 'arm': 'centers' must be an array of numbers, got str"),
])
def test_wrong_types_name_the_link_and_key(uos, tmp_path, change, says):
    path = tmp_path / "keep.json"
    path.write_text("old\n")
    links = tree()
    change(links)
    with pytest.raises(TypeError, match=re.escape(says)):
        uos.write_link_spheres(str(path), links)
    assert path.read_text() == "old\n"


def test_path_errors(uos, tmp_path):
    with pytest.raises(uos.UosError, match="unknown extension"):
        uos.write_link_spheres(str(tmp_path / "x.csv"), tree())
    missing = str(tmp_path / "nowhere" / "x.urdf")
    with pytest.raises(uos.UosError, match=re.escape(missing)):
        uos.write_link_spheres(missing, tree())
    with pytest.raises(uos.UosError, match="no links"):
        uos.write_link_spheres(str(tmp_path / "x.json"), [])


def test_fit_result_has_cover_figures(uos):
    result = uos.simplify(np.zeros((1, 3)), np.ones(1), count=1)
    assert math.isnan(result.worst_gap) and math.isnan(result.worst_protrusion)
    assert result.cover_certified is False
