"""The packages scripts/make_wheel.py makes (the build runs it): the uos wheel needs nothing
from the system beyond glibc, libstdc++ and libgcc_s, and installs with pip into a fresh venv
where ``import uos`` converts a mesh without loading any system copy of what it vendors. (The
Blender packages are installed in Blender by scripts/test-extension.sh.)"""

import glob
import os
import re
import subprocess
import sys
import zipfile

import pytest

from conftest import BUILD_DIR, REPO

# The system libraries a Linux wheel may use (as manylinux allows).
ALLOWED = re.compile(r"^(linux-vdso\.so|ld-linux-x86-64\.so|libc\.so|libm\.so|libpthread\.so|libdl\.so|"
                     r"librt\.so|libstdc\+\+\.so|libgcc_s\.so)")
VENDORED = re.compile(r"(openvdb|tbb|Imath|boost|blosc|gmp|log4cplus|snappy|lz4|zstd|lzma|bz2|libz\.|uos)", re.I)


@pytest.fixture(scope="module")
def wheel():
    wheels = glob.glob(str(BUILD_DIR / "dist" / "uos-*-cp311-cp311-linux_x86_64.whl"))
    assert len(wheels) == 1, f"expected one uos wheel in {BUILD_DIR / 'dist'} (the build makes it): {wheels}"
    return wheels[0]


@pytest.fixture(scope="module")
def unpacked(wheel, tmp_path_factory):
    target = tmp_path_factory.mktemp("wheel")
    with zipfile.ZipFile(wheel) as z:
        z.extractall(target)
    return target


def elf_files(root):
    return [p for p in root.rglob("*") if p.is_file() and p.read_bytes()[:4] == b"\x7fELF"]


def test_wheel_holds_the_module_its_stub_the_batch_runner_and_its_metadata(unpacked):
    names = {str(p.relative_to(unpacked)) for p in unpacked.rglob("*") if p.is_file()}
    assert "uos.cpython-311-x86_64-linux-gnu.so" in names and "uos.pyi" in names
    assert "uos_batch.py" in names  # python3 -m uos_batch, which `uos batch` runs
    info = [n for n in names if n.endswith(".dist-info/RECORD")]
    assert len(info) == 1
    record = (unpacked / info[0]).read_text().splitlines()
    assert {line.split(",")[0] for line in record} == names  # every file recorded, no more


def test_every_library_resolves_inside_the_wheel_or_to_the_allowed_set(unpacked):
    files = elf_files(unpacked)
    assert len(files) > 10  # the module, libuos, OpenVDB, TBB, ...
    inside = {p.name for p in files}
    for path in files:
        dynamic = subprocess.run(["readelf", "-d", str(path)], check=True, capture_output=True, text=True).stdout
        for needed in re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", dynamic):
            assert needed in inside or ALLOWED.match(needed), f"{path.name} needs {needed}"
        # ldd resolves the whole tree: nothing outside the wheel but the allowed set.
        env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
        for line in subprocess.run(["ldd", str(path)], check=True, capture_output=True, text=True,
                                   env=env).stdout.splitlines():
            match = re.match(r"\s*(\S+) => (\S+)", line)
            assert "not found" not in line, f"{path.name}: {line.strip()}"
            if match and not ALLOWED.match(match.group(1)):
                assert str(unpacked) in match.group(2), f"{path.name}: {line.strip()}"


def test_pip_installs_the_wheel_into_a_fresh_venv(wheel, tmp_path):
    venv = tmp_path / "venv"
    subprocess.run(["/usr/bin/python3", "-m", "venv", str(venv)], check=True)
    python = str(venv / "bin" / "python")
    cache = os.environ.get("UOS_CACHE") or "/var/cache/uos"
    pip = [python, "-m", "pip", "install", "-q", "--disable-pip-version-check", "--cache-dir",
           os.path.join(cache, "pip")]
    subprocess.run(pip + ["-r", str(REPO / "scripts" / "requirements" / "wheel-test.txt"), wheel], check=True)
    script = r"""
import json, numpy as np
def files():
    return {l.split()[-1] for l in open("/proc/self/maps") if "/" in l.split()[-1]}
before = files()
import uos
v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
t = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
r = uos.convert_mesh(v, t, resolution=32)
print(json.dumps({"file": uos.__file__, "spheres": len(r.radii), "loaded": sorted(files() - before)}))
"""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LD_LIBRARY_PATH")}
    out = subprocess.run([python, "-c", script], check=True, capture_output=True, text=True, env=env,
                         cwd=tmp_path).stdout
    import json
    report = json.loads(out.strip().splitlines()[-1])
    assert report["file"].startswith(str(venv)), report["file"]
    assert report["spheres"] > 100
    system = [p for p in report["loaded"] if not p.startswith(str(venv)) and VENDORED.search(os.path.basename(p))]
    assert not system, f"loaded from the system: {system}"
    assert any("uos.libs/libopenvdb" in p for p in report["loaded"])
    # The batch runner comes with the wheel: `python -m uos_batch` works without the build tree.
    usage = subprocess.run([python, "-m", "uos_batch", "--help"], check=True, capture_output=True, text=True,
                           env=env, cwd=tmp_path).stdout
    assert "--scheduler" in usage
