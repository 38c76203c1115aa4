"""Fixtures for the add-on tests; they run inside Blender (see run_tests.py).

Outside Blender (no ``bpy``) the tests in this folder are not collected, so a
plain ``pytest tests/`` does not fail on them.
"""

import os
import sys
import tarfile

import pytest

try:
    import bpy
except ImportError:  # plain Python: these tests need Blender
    bpy = None
    collect_ignore_glob = ["test_*.py"]
else:
    from bl_helpers import ADDON, addon_enabled

CGAL_DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"
BUNNY_MEMBER = "data/meshes/bunny00.off"


@pytest.fixture(scope="session")
def uos():
    """The real native module (the tests fail, not skip, without it)."""
    try:
        import uos as module
    except ImportError as ex:
        pytest.fail(f"cannot import uos ({ex}); build it and set UOS_BUILD_DIR. sys.path={sys.path}")
    return module


@pytest.fixture(scope="session")
def addon():
    """The enabled add-on package."""
    import addon_utils

    loaded, enabled = addon_utils.check(ADDON)
    assert loaded and enabled, "run the tests with tests/blender/run_tests.py"
    return sys.modules[ADDON]


@pytest.fixture
def factory_scene(addon):
    """A fresh factory-startup scene (Cube 2x2x2 at the origin, Camera, Light)."""
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    assert addon_enabled(), "reading the factory startup file disabled the add-on"
    yield bpy.context.scene


@pytest.fixture(scope="session")
def bunny_path(tmp_path_factory):
    """bunny00.off extracted from CGAL's data tarball into a temporary folder."""
    if not os.path.isfile(CGAL_DATA):
        pytest.fail(f"{CGAL_DATA} is missing: install libcgal-dev")
    target = tmp_path_factory.mktemp("cgal")
    with tarfile.open(CGAL_DATA) as archive:
        archive.extract(archive.getmember(BUNNY_MEMBER), path=target)
    return str(target / BUNNY_MEMBER)
