"""Run the add-on tests with pytest inside Blender.

    blender -b --factory-startup --python-exit-code 1 \\
        --python tests/blender/run_tests.py [-- PYTEST_ARGS...]
    VENV/bin/python tests/blender/run_tests.py [-- PYTEST_ARGS...]   # a bpy wheel's venv

(``scripts/test-blender.sh`` runs it on every supported version.)

* ``UOS_EXPECT_BLENDER`` (e.g. ``4.5``): exit 2 unless this is that Blender version.
* ``UOS_BUILD_DIR`` (default ``<repo>/build``): its ``python/`` folder, which
  holds ``uos.cpython-*.so``, is put on ``sys.path``.
* The repo's ``addon/`` folder is put on ``sys.path`` and the add-on is enabled
  through Blender's own ``addon_utils.enable`` (as the Preferences do).
* Blender exits with pytest's exit code (``sys.exit``), so a failing test makes
  the ``blender`` process exit non-zero.
"""

import os
import sys

sys.dont_write_bytecode = True  # keep __pycache__ out of the work tree

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TESTS_DIR = os.path.join(REPO, "tests", "blender")
ADDON_PARENT = os.path.join(REPO, "addon")
ADDON_NAME = "union_of_spheres"


def setup_paths():
    """Make ``uos`` and the add-on importable; return the build dir used."""
    build_dir = os.path.abspath(os.environ.get("UOS_BUILD_DIR", os.path.join(REPO, "build")))
    for path in (os.path.join(build_dir, "python"), ADDON_PARENT):
        if path not in sys.path:
            sys.path.insert(0, path)
    return build_dir


def enable_addon():
    """Enable the add-on with ``addon_utils.enable``; exit 2 when that fails."""
    import addon_utils

    errors = []
    module = addon_utils.enable(ADDON_NAME, default_set=True, handle_error=errors.append)
    if module is None:
        print(f"run_tests: could not enable add-on {ADDON_NAME!r}: {errors}", file=sys.stderr)
        sys.exit(2)
    return module


def pytest_args():
    """Arguments after ``--`` on the Blender command line go to pytest."""
    argv = sys.argv
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    return [TESTS_DIR, "-q", "-p", "no:cacheprovider", *extra]


def main():
    import bpy  # inside Blender: loaded; a bpy wheel: starts Blender as a module

    expected = os.environ.get("UOS_EXPECT_BLENDER", "")
    version = ".".join(map(str, bpy.app.version))
    if expected and not (version + ".").startswith(expected + "."):
        print(f"run_tests: expected Blender {expected}, got {version}", file=sys.stderr)
        sys.exit(2)
    build_dir = setup_paths()
    module = enable_addon()
    print(f"run_tests: Blender {bpy.app.version_string}, add-on {module.__name__} from {module.__file__}; "
          f"UOS_BUILD_DIR={build_dir}")
    import pytest

    sys.exit(int(pytest.main(pytest_args())))


if __name__ == "__main__":
    main()
