"""Fit sphere sets to a small robot and write them for planners: URDF, cuRobo YAML, MJCF, JSON.

    /usr/bin/python3 examples/robot_spheres.py [--budget 300] [--out DIR] [-- UOS_ROBOT_OPTIONS...]

Writes the robot the tests use (``tests/python/test_cli_robot.py``): a world root without
geometry, a box base, two links whose collision meshes are CGAL's hand and knot1 (the knot scaled
unevenly), a visual-only link (CGAL's elephant) and a capsule tip, joined by fixed, revolute and
prismatic joints with offsets and rotations, as ``DIR/clibot_description/urdf/clibot.urdf``
(meshes by ``package://`` and relative paths). Then runs ``uos robot`` (``$UOS_BUILD_DIR/bin/uos``,
default ``<repo>/build/bin/uos``) with ``--budget`` spheres, writing ``DIR/clibot_spheres.urdf``,
``.yml``, ``.xml`` and ``.json``, and prints its per-link table; options after ``--`` go to
``uos robot`` as they are (e.g. ``-- --link-budget tip=2 --resolution 24``). DIR defaults to a new temporary
folder. The meshes come from libcgal-dev's data tarball; without it the example stops with a message.
"""
import argparse
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CGAL_DATA = Path("/usr/share/doc/libcgal-dev/data.tar.gz")
MESHES = ("hand.off", "knot1.off", "elephant.off")

URDF = """<?xml version="1.0"?>
<robot name="clibot">
  <link name="world"/>
  <link name="base">
    <visual><geometry><box size="0.3 0.2 0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.05" rpy="0 0 0.2"/><geometry><box size="0.3 0.2 0.1"/></geometry></collision>
  </link>
  <link name="upper">
    <collision><origin xyz="0 0 0.15" rpy="0.2 0 0"/>
      <geometry><mesh filename="package://clibot_description/meshes/hand.off" scale="0.3 0.3 0.3"/></geometry></collision>
  </link>
  <link name="fore">
    <collision><origin xyz="0.02 0 0" rpy="0 0.3 0"/>
      <geometry><mesh filename="../meshes/knot1.off" scale="0.25 0.35 0.25"/></geometry></collision>
  </link>
  <link name="tool">
    <visual><origin xyz="0 0.01 0" rpy="0 0 0.5"/>
      <geometry><mesh filename="../meshes/elephant.off" scale="0.2 0.2 0.2"/></geometry></visual>
  </link>
  <link name="tip">
    <collision><origin xyz="0 0 0.05" rpy="1.2 0 0"/><geometry><capsule radius="0.03" length="0.1"/></geometry></collision>
  </link>
  <joint name="world_base" type="fixed"><parent link="world"/><child link="base"/>
    <origin xyz="0.1 0 0" rpy="0 0 0.3"/></joint>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0.5 -0.3 0.8"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="2" effort="10" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0.05 0.3" rpy="-0.4 0.6 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="fore"/><child link="tool"/>
    <origin xyz="0.2 0 0.05" rpy="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>
  <joint name="tip_mount" type="fixed"><parent link="tool"/><child link="tip"/>
    <origin xyz="0 0 0.1" rpy="0 0.7 0.4"/></joint>
</robot>
"""


def extract_meshes(folder):
    """CGAL's MESHES into @folder; raises FileNotFoundError naming what is missing."""
    if not CGAL_DATA.is_file():
        raise FileNotFoundError(f"{CGAL_DATA} is missing: install libcgal-dev (its data tarball holds the meshes)")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with tarfile.open(CGAL_DATA) as tar:
        for name in MESHES:
            try:
                member = tar.getmember(f"data/meshes/{name}")
            except KeyError:
                raise FileNotFoundError(f"{CGAL_DATA} lacks data/meshes/{name}") from None
            (folder / name).write_bytes(tar.extractfile(member).read())
    return folder


def write_robot(root, meshes, text=URDF):
    """<root>/clibot_description/{urdf/clibot.urdf, meshes/*.off} from the folder @meshes; returns the URDF's path."""
    root, meshes = Path(root), Path(meshes)
    pkg = root / "clibot_description"
    (pkg / "urdf").mkdir(parents=True, exist_ok=True)
    (pkg / "meshes").mkdir(exist_ok=True)
    for name in MESHES:
        (pkg / "meshes" / name).write_bytes((meshes / name).read_bytes())
    urdf = pkg / "urdf" / "clibot.urdf"
    urdf.write_text(text)
    return urdf


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=300, help="spheres over all links (default 300)")
    ap.add_argument("--out", help="folder for the robot and its sphere files (default: a new temporary one)")
    ap.add_argument("uos_options", nargs=argparse.REMAINDER,
                    help="after --: further options for uos robot (see uos robot --help); "
                         "--budget and --out go before the --")
    args = ap.parse_args()
    extra = args.uos_options[1:] if args.uos_options[:1] == ["--"] else args.uos_options
    tool = Path(os.environ.get("UOS_BUILD_DIR") or REPO / "build").resolve() / "bin" / "uos"
    if not tool.is_file():
        sys.exit(f"robot_spheres: {tool} not found: build the project first (scripts/build.sh)")
    out = Path(args.out or tempfile.mkdtemp(prefix="clibot_"))
    try:
        meshes = extract_meshes(out / "cgal_meshes")
    except FileNotFoundError as e:
        sys.exit(f"robot_spheres: {e}")
    urdf = write_robot(out, meshes)
    command = [str(tool), "robot", str(urdf), "--budget", str(args.budget), *extra]
    for ext in ("urdf", "yml", "xml", "json"):
        command += ["-o", str(out / f"clibot_spheres.{ext}")]
    print("$", " ".join(command), flush=True)
    sys.exit(subprocess.run(command).returncode)


if __name__ == "__main__":
    main()
