#!/usr/bin/env python3
"""Package the native module so that it needs nothing from the system beyond glibc, libstdc++
and libgcc_s, the way ``auditwheel repair`` makes manylinux wheels:

* every other shared library the module loads (libuos, OpenVDB, TBB, Imath, Boost.Iostreams,
  Blosc, GMP, log4cplus, the compressors) is copied into ``uos.libs/``, renamed with a hash of
  its contents (``libopenvdb-1a2b3c4d.so.10.0``) and its soname and every reference to it
  rewritten (patchelf), so it can never be confused with a copy Blender or the system already
  loaded (Blender ships its own OpenVDB and TBB); each finds the others by ``RUNPATH=$ORIGIN``,
  the module by ``$ORIGIN/uos.libs``;
* ``build/dist/uos-VERSION-cp311-cp311-linux_x86_64.whl``: the module, its stub, the batch
  runner ``uos_batch.py`` and ``uos.libs``
  (``pip install`` it; Blender 4.2+ installs it from the extension's manifest);
* ``build/union_of_spheres-VERSION.zip``: the Blender 4.2+ extension (``blender_manifest.toml``
  lists ``wheels/<the wheel>``);
* ``build/union_of_spheres.zip``: the add-on for Blender 3.x (``bl_info``; the module and
  ``uos.libs`` in its ``lib/``; no manifest, so 4.2+ does not take it for a broken extension).

Usage: python3 scripts/make_wheel.py [BUILD_DIR]   (default: build; needs patchelf)
"""

import base64
import glob
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ADDON = os.path.join(REPO, "addon", "union_of_spheres")
PYTHON_TAG = "cp311"
PLATFORM_TAG = "linux_x86_64"
LIBS = "uos.libs"
# Beside the module: its stub and the batch runner (python3 -m uos_batch, run by `uos batch`).
PURE_PYTHON = ("uos.pyi", "uos_batch.py")

# What a Linux wheel may take from the system (as manylinux does): glibc's libraries, the C++
# runtime and the GCC runtime.
SYSTEM_LIBRARIES = re.compile(
    r"^(linux-vdso\.so|ld-linux-x86-64\.so|libc\.so|libm\.so|libpthread\.so|libdl\.so|librt\.so|"
    r"libstdc\+\+\.so|libgcc_s\.so)")


def is_system_library(name):
    return bool(SYSTEM_LIBRARIES.match(os.path.basename(name)))


def run(*command):
    return subprocess.run(command, check=True, capture_output=True, text=True).stdout


def dependencies(path):
    """{soname: resolved path} of every library ``path`` loads, transitively (ldd)."""
    found = {}
    for line in run("ldd", path).splitlines():
        match = re.match(r"\s*(\S+) => (\S+) \(0x", line)
        if match:
            found[match.group(1)] = match.group(2)
        elif "not found" in line:
            raise SystemExit(f"make_wheel: {path}: {line.strip()}")
    return found


def needed(path):
    """The DT_NEEDED entries of ``path``."""
    return [m.group(1) for m in re.finditer(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]",
                                            run("readelf", "-d", path))]


# TBB loads its allocator with dlopen("libtbbmalloc.so.2"), a name no run path rewrite reaches:
# the vendored allocator gets a name of the same length, written over that string in the
# vendored libtbb (else the system's or Blender's allocator would be loaded by that name).
DLOPENED = {"libtbbmalloc.so.2": "libuosmalloc.so.2"}


def vendored_name(soname, path):
    """``libfoo.so.1.2`` -> ``libfoo-<hash8>.so.1.2`` (auditwheel's scheme)."""
    if soname in DLOPENED:
        return DLOPENED[soname]
    with open(path, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()[:8]
    stem, dot, rest = soname.partition(".so")
    return f"{stem}-{digest}{dot}{rest}"


def version():
    with open(os.path.join(REPO, "CMakeLists.txt")) as f:
        return re.search(r"project\(\S+ VERSION ([0-9.]+)", f.read()).group(1)


def stage_module(build_dir, target):
    """Copy the module, its stub and its vendored libraries into ``target``; return the
    module's file name."""
    modules = glob.glob(os.path.join(build_dir, "python", "uos.cpython-311-*.so"))
    if len(modules) != 1:
        raise SystemExit(f"make_wheel: expected one uos.cpython-311-*.so in {build_dir}/python, found {modules}")
    module = modules[0]
    libs = os.path.join(target, LIBS)
    os.makedirs(libs)
    renamed = {}  # soname -> vendored name
    for soname, path in sorted(dependencies(module).items()):
        if not is_system_library(soname):
            renamed[soname] = vendored_name(soname, path)
            shutil.copyfile(path, os.path.join(libs, renamed[soname]))
            os.chmod(os.path.join(libs, renamed[soname]), 0o755)
    staged = os.path.join(target, os.path.basename(module))
    shutil.copyfile(module, staged)
    for name in PURE_PYTHON:
        shutil.copyfile(os.path.join(build_dir, "python", name), os.path.join(target, name))
    for path in [os.path.join(libs, name) for name in renamed.values()]:
        with open(path, "rb") as f:
            data = f.read()
        patched = data
        for old, new in DLOPENED.items():
            assert len(old) == len(new)
            patched = patched.replace(old.encode() + b"\0", new.encode() + b"\0")
        if patched != data:
            with open(path, "wb") as f:
                f.write(patched)
    for path in [staged] + [os.path.join(libs, name) for name in renamed.values()]:
        replace = []
        for entry in needed(path):
            if entry in renamed:
                replace += ["--replace-needed", entry, renamed[entry]]
        if replace:
            run("patchelf", *replace, path)
        if path == staged:
            run("patchelf", "--set-rpath", "$ORIGIN/" + LIBS, path)
        else:
            soname = next(s for s, n in renamed.items() if n == os.path.basename(path))
            run("patchelf", "--set-soname", renamed[soname], path)  # one change per call: patchelf
            run("patchelf", "--set-rpath", "$ORIGIN", path)  # 0.14 mixes up a soname and a run path
    return os.path.basename(module)


def record_line(root, relative):
    with open(os.path.join(root, relative), "rb") as f:
        data = f.read()
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{relative},sha256={digest},{len(data)}"


def write_wheel(stage, out_dir, ver):
    info = f"uos-{ver}.dist-info"
    os.makedirs(os.path.join(stage, info))
    with open(os.path.join(stage, info, "METADATA"), "w") as f:
        f.write(f"Metadata-Version: 2.1\nName: uos\nVersion: {ver}\n"
                "Summary: Unions of spheres from meshes, volumes and point clouds (V. Ranjan's method)\n"
                "License: GPL-3.0-or-later\nRequires-Python: ==3.11.*\nRequires-Dist: numpy\n")
    with open(os.path.join(stage, info, "WHEEL"), "w") as f:
        f.write(f"Wheel-Version: 1.0\nGenerator: union_of_spheres scripts/make_wheel.py\n"
                f"Root-Is-Purelib: false\nTag: {PYTHON_TAG}-{PYTHON_TAG}-{PLATFORM_TAG}\n")
    files = sorted(os.path.relpath(os.path.join(d, n), stage) for d, _, names in os.walk(stage) for n in names)
    lines = [record_line(stage, name) for name in files] + [f"{info}/RECORD,,"]
    with open(os.path.join(stage, info, "RECORD"), "w") as f:
        f.write("\n".join(lines) + "\n")
    os.makedirs(out_dir, exist_ok=True)
    wheel = os.path.join(out_dir, f"uos-{ver}-{PYTHON_TAG}-{PYTHON_TAG}-{PLATFORM_TAG}.whl")
    with zipfile.ZipFile(wheel, "w", zipfile.ZIP_DEFLATED) as z:
        for name in files + [f"{info}/RECORD"]:
            z.write(os.path.join(stage, name), name)
    return wheel


def addon_files():
    """(path, name inside the add-on folder) of the add-on's sources."""
    for name in sorted(os.listdir(ADDON)):
        if name.endswith(".py") or name == "blender_manifest.toml":
            yield os.path.join(ADDON, name), name


def write_extension(build_dir, wheel, ver):
    """The 4.2+ extension: the add-on, its manifest listing the wheel, and the wheel."""
    path = os.path.join(build_dir, f"union_of_spheres-{ver}.zip")
    with open(os.path.join(ADDON, "blender_manifest.toml")) as f:
        manifest = f.read()
    listed = f'wheels = ["./wheels/{os.path.basename(wheel)}"]'
    if listed not in manifest:
        raise SystemExit(f"make_wheel: {ADDON}/blender_manifest.toml must list the wheel: {listed}")
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for source, name in addon_files():
            z.write(source, name)
        z.write(wheel, "wheels/" + os.path.basename(wheel))
    return path


def write_legacy_addon(build_dir, stage):
    """The 3.x add-on zip: union_of_spheres/ with the module and uos.libs in lib/."""
    path = os.path.join(build_dir, "union_of_spheres.zip")
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for source, name in addon_files():
            if name != "blender_manifest.toml":
                z.write(source, "union_of_spheres/" + name)
        for d, _, names in os.walk(stage):
            for n in sorted(names):
                full = os.path.join(d, n)
                if ".dist-info" not in full:
                    z.write(full, "union_of_spheres/lib/" + os.path.relpath(full, stage))
    return path


def main():
    build_dir = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(REPO, "build"))
    if shutil.which("patchelf") is None:
        raise SystemExit("make_wheel: patchelf is missing (apt-get install patchelf)")
    ver = version()
    with tempfile.TemporaryDirectory() as tmp:
        stage = os.path.join(tmp, "wheel")
        stage_module(build_dir, stage)
        legacy = write_legacy_addon(build_dir, stage)
        wheel = write_wheel(stage, os.path.join(build_dir, "dist"), ver)
    extension = write_extension(build_dir, wheel, ver)
    for path in (wheel, extension, legacy):
        print(f"make_wheel: {os.path.relpath(path, REPO)} ({os.path.getsize(path) / 1e6:.1f} MB)")


if __name__ == "__main__":
    main()
