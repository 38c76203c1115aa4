"""Shared setup for the Python tests of the `uos` module and CLI.

The module is imported from <build>/python, where <build> is $UOS_BUILD_DIR or <repo>/build.
Meshes come from Debian's CGAL data tarball; a missing tarball is a failure, not a skip.
"""
import os
import sys
import tarfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BUILD_DIR = Path(os.environ.get("UOS_BUILD_DIR") or (REPO / "build")).resolve()
PYTHON_DIR = BUILD_DIR / "python"
CLI_PATH = BUILD_DIR / "bin" / "uos"
CGAL_TARBALL = Path("/usr/share/doc/libcgal-dev/data.tar.gz")
CGAL_MESHES = ("bunny00.off", "knot1.off", "hand.off", "cube-ouvert.off", "holes.off")

if str(PYTHON_DIR) not in sys.path:
    sys.path.insert(0, str(PYTHON_DIR))
_here = str(Path(__file__).resolve().parent)
if _here not in sys.path:
    sys.path.insert(0, _here)


@pytest.fixture(scope="session")
def uos():
    """The compiled module; failing (not skipping) when it is not built."""
    try:
        import uos as module
    except ImportError as e:  # pragma: no cover - environment problem
        pytest.fail(f"cannot import uos from {PYTHON_DIR}: {e}")
    return module


def extract_cgal_meshes(names, out):
    """Write data/meshes/<name> of the CGAL tarball into the folder ``out`` for each name;
    failing (not skipping) when the tarball or a mesh is missing. Returns ``out``."""
    if not CGAL_TARBALL.is_file():
        pytest.fail(f"{CGAL_TARBALL} is missing: install libcgal-dev (its data tarball holds the test meshes)")
    wanted = {f"data/meshes/{name}" for name in names}
    with tarfile.open(CGAL_TARBALL) as tar:
        members = [m for m in tar.getmembers() if m.name in wanted and m.isfile()]
        found = {m.name for m in members}
        missing = wanted - found
        if missing:
            pytest.fail(f"{CGAL_TARBALL} lacks {sorted(missing)}")
        for m in members:
            src = tar.extractfile(m)
            (out / Path(m.name).name).write_bytes(src.read())
    return out


@pytest.fixture(scope="session")
def cgal_meshes(tmp_path_factory):
    """Directory holding the CGAL sample meshes (bunny00.off, knot1.off, ...)."""
    return extract_cgal_meshes(CGAL_MESHES, tmp_path_factory.mktemp("cgal"))


@pytest.fixture(scope="session")
def cli():
    """Path of the uos command-line tool."""
    if not CLI_PATH.is_file() or not os.access(CLI_PATH, os.X_OK):
        pytest.fail(f"{CLI_PATH} is missing or not executable: build the project first")
    return str(CLI_PATH)


@pytest.fixture(scope="session")
def bunny(uos, cgal_meshes):
    """(vertices, triangles) of bunny00.off, read once."""
    return uos.read_mesh(str(cgal_meshes / "bunny00.off"))
