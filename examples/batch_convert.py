"""Convert every mesh in a folder with the uos command-line tool, showing progress.

    blender -b --factory-startup --python examples/batch_convert.py -- IN_DIR OUT_DIR [--resolution 64]
    /usr/bin/python3 examples/batch_convert.py IN_DIR OUT_DIR            (works as well)

Runs ``uos convert`` (``$UOS_BUILD_DIR/bin/uos``, default ``<repo>/build/bin/uos``) on each
``.obj .off .ply .stl`` file of IN_DIR, passing its per-stage progress through, and writes
``OUT_DIR/<name>.ply`` sphere files. One failing file is reported with the tool's message and
does not stop the others; the exit code is the number of failures. Without IN_DIR's meshes,
``--cgal`` fills a temporary folder with CGAL's hand, knot1 and bunny00.
"""

import argparse
import os
import subprocess
import sys
import tarfile
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CGAL_DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"
MESHES = (".obj", ".off", ".ply", ".stl")


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    parser = argparse.ArgumentParser(prog="batch_convert.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("input", nargs="?", help="folder of meshes")
    parser.add_argument("output", help="folder for the sphere files")
    parser.add_argument("--resolution", type=int, default=64, help="voxels on the longest side (default 64)")
    parser.add_argument("--cgal", action="store_true", help="convert CGAL's hand, knot1 and bunny00")
    return parser.parse_args(argv)


def main():
    args = parse_args()
    build = os.path.abspath(os.environ.get("UOS_BUILD_DIR", os.path.join(REPO, "build")))
    tool = os.path.join(build, "bin", "uos")
    if not os.path.isfile(tool):
        sys.exit(f"batch_convert: {tool} not found: build the project first (scripts/build.sh)")
    folder = args.input
    if args.cgal:
        folder = tempfile.mkdtemp()
        with tarfile.open(CGAL_DATA) as archive:
            for name in ("hand", "knot1", "bunny00"):
                member = archive.getmember(f"data/meshes/{name}.off")
                member.name = os.path.basename(member.name)
                archive.extract(member, path=folder)
    if not folder or not os.path.isdir(folder):
        sys.exit("batch_convert: give a folder of meshes (or --cgal)")
    files = sorted(f for f in os.listdir(folder) if f.lower().endswith(MESHES))
    os.makedirs(args.output, exist_ok=True)
    failures = 0
    for k, name in enumerate(files, 1):
        out = os.path.join(args.output, os.path.splitext(name)[0] + ".ply")
        print(f"[{k}/{len(files)}] {name}", flush=True)
        start = time.perf_counter()
        # The tool prints one line per finished stage on stderr: pass it through.
        proc = subprocess.run([tool, "convert", os.path.join(folder, name), "-o", out,
                               "--resolution", str(args.resolution)], capture_output=True, text=True)
        for line in proc.stderr.splitlines():
            print("    " + line, flush=True)
        if proc.returncode != 0:
            failures += 1
            print(f"    FAILED ({proc.returncode})", flush=True)
            continue
        print(f"    -> {out} ({time.perf_counter() - start:.2f} s)", flush=True)
    print(f"batch_convert: {len(files) - failures} of {len(files)} converted into {args.output}")
    sys.exit(failures)


if __name__ == "__main__":
    main()
