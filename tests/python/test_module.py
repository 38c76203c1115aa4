"""Module basics: import from the system interpreter, exception hierarchy, version."""
import re
import subprocess

import numpy as np

from conftest import PYTHON_DIR


def test_import_from_system_python():
    # The module is built for /usr/bin/python3 (3.11); importing it there must work in a
    # fresh interpreter, not only inside this pytest process.
    code = (
        "import sys; sys.path.insert(0, %r); import uos; "
        "print(uos.__file__); print(sys.version_info[:2])" % str(PYTHON_DIR)
    )
    out = subprocess.run(["/usr/bin/python3", "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith(str(PYTHON_DIR))
    assert lines[1] == "(3, 11)"


def test_module_is_the_built_one(uos):
    assert uos.__file__.startswith(str(PYTHON_DIR))


def test_exception_hierarchy(uos):
    assert issubclass(uos.UosError, RuntimeError)
    assert issubclass(uos.Cancelled, uos.UosError)
    assert issubclass(uos.Cancelled, RuntimeError)
    assert not issubclass(uos.UosError, uos.Cancelled)


def test_version(uos):
    assert isinstance(uos.__version__, str)
    assert re.fullmatch(r"\d+\.\d+\.\d+", uos.__version__), uos.__version__


def test_one_version_everywhere(uos, cli):
    """CMake's project(VERSION) is the only place the version is written: the CLI and the
    module report it, and the add-on's bl_info and extension manifest must say the same."""
    import ast
    from pathlib import Path
    repo = Path(__file__).resolve().parents[2]
    cmake = re.search(r"project\(\S+ VERSION ([0-9.]+)", (repo / "CMakeLists.txt").read_text()).group(1)
    assert uos.__version__ == cmake
    out = subprocess.run([cli, "--version"], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0
    assert out.stdout.strip() == "uos " + cmake
    addon = repo / "addon" / "union_of_spheres"
    tree = ast.parse((addon / "__init__.py").read_text())
    bl_info = next(ast.literal_eval(n.value) for n in tree.body
                   if isinstance(n, ast.Assign) and any(getattr(t, "id", "") == "bl_info" for t in n.targets))
    assert ".".join(map(str, bl_info["version"])) == cmake, "bl_info in addon/union_of_spheres/__init__.py"
    manifest = re.search(r'^version = "([0-9.]+)"', (addon / "blender_manifest.toml").read_text(), re.M).group(1)
    assert manifest == cmake, "version in addon/union_of_spheres/blender_manifest.toml"


def test_thread_limit(uos):
    """set_thread_limit caps the library's threads in this process; 0 lifts the cap."""
    import os
    try:
        uos.set_thread_limit(1)
        assert uos.thread_limit() == 1
        v = np.array([(x, y, z) for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
        quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        t = np.array([tri for q in quads for tri in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))], dtype=np.int64)
        assert len(uos.convert_mesh(v, t, resolution=16).radii) > 0  # works under the cap
    finally:
        uos.set_thread_limit(0)
    assert uos.thread_limit() == os.cpu_count()
