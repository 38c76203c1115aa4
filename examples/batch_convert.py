"""Convert every mesh in a folder with `uos batch`, showing a line per finished file.

    blender -b --factory-startup --python examples/batch_convert.py -- IN_DIR OUT_DIR [--resolution 64]
    /usr/bin/python3 examples/batch_convert.py IN_DIR OUT_DIR            (works as well)
    /usr/bin/python3 examples/batch_convert.py --cgal OUT_DIR [--workers 2]

Runs ``uos batch IN_DIR -o OUT_DIR`` (``$UOS_BUILD_DIR/bin/uos``, default ``<repo>/build/bin/uos``;
it runs ``/usr/bin/python3 -m uos_batch``, not Blender's Python, so the pool's processes are plain
Python processes): every mesh under IN_DIR becomes ``OUT_DIR/<relative path>.ply``, in a pool of
``--workers`` processes (default one per CPU) or on a Dask cluster with ``--scheduler``; a line per
file and a summary go to stdout, and ``OUT_DIR/batch_report.csv`` has a row per file. A failing
file is reported with its message and does not stop the others; a rerun skips files whose output
is up to date. The exit code is uos batch's: 0 when every file converted, 1 when any failed.
Without IN_DIR's meshes, ``--cgal`` fills a temporary folder with CGAL's hand, knot1 and bunny00.
"""

import argparse
import os
import subprocess
import sys
import tarfile
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CGAL_DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    parser = argparse.ArgumentParser(prog="batch_convert.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("input", nargs="?", help="folder of meshes")
    parser.add_argument("output", help="folder for the sphere files")
    parser.add_argument("--resolution", type=int, default=64, help="voxels on the longest side (default 64)")
    parser.add_argument("--workers", type=int, help="processes (default: one per CPU)")
    parser.add_argument("--scheduler", help="a Dask scheduler address (tcp://HOST:8786)")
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
    command = [tool, "batch", folder, "-o", args.output, "--resolution", str(args.resolution)]
    if args.workers:
        command += ["--workers", str(args.workers)]
    if args.scheduler:
        command += ["--scheduler", args.scheduler]
    sys.stdout.flush()
    # Its progress lines (stderr) go to stdout with the rest of what Blender prints.
    sys.exit(subprocess.run(command, stderr=subprocess.STDOUT).returncode)


if __name__ == "__main__":
    main()
