#!/usr/bin/env python3
"""Bench of `uos batch`: files per minute on the 20 small CGAL meshes of
tests/python/test_batch.py, with the local process pool at 1 and 2 workers and on a Dask
LocalCluster of 2 single-threaded workers (each run from scratch, --force, into a fresh
folder; wall time of the whole `uos batch` command, start-up included).

Usage: /usr/bin/python3 bench/run_batch.py [BUILD_DIR] [--resolution R]   (default build, 64)
"""
import argparse
import os
import subprocess
import sys
import tarfile
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "tests", "python"))
from test_batch import BATCH_MESHES  # noqa: E402  (one list for the test and the bench)

CGAL_TARBALL = "/usr/share/doc/libcgal-dev/data.tar.gz"


def extract(folder):
    with tarfile.open(CGAL_TARBALL) as tar:
        for name in BATCH_MESHES:
            data = tar.extractfile(f"data/meshes/{name}").read()
            with open(os.path.join(folder, name), "wb") as f:
                f.write(data)


def run(cli, folder, out, resolution, *extra):
    start = time.perf_counter()
    proc = subprocess.run([cli, "batch", folder, "-o", out, "--resolution", str(resolution), "--quiet",
                           "--force", *extra], capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        with open(os.path.join(out, "batch_report.csv")) as f:
            report = f.read()
        raise SystemExit(f"run_batch: uos batch {' '.join(extra)} failed:\n{proc.stderr}{report}")
    return seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("build", nargs="?", default=os.environ.get("UOS_BUILD_DIR", os.path.join(REPO, "build")))
    parser.add_argument("--resolution", type=int, default=64)
    args = parser.parse_args()
    build = os.path.abspath(args.build)
    cli = os.path.join(build, "bin", "uos")
    with tempfile.TemporaryDirectory() as tmp:
        folder = os.path.join(tmp, "meshes")
        os.makedirs(folder)
        extract(folder)
        rows = []
        for workers in (1, 2):
            s = run(cli, folder, os.path.join(tmp, f"pool{workers}"), args.resolution, "--workers", str(workers))
            rows.append((f"local pool, {workers} worker{'s' * (workers > 1)}", s))
        sys.path.insert(0, os.path.join(build, "python"))  # the workers are spawned with this sys.path
        import distributed
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                      dashboard_address=None) as cluster:
            s = run(cli, folder, os.path.join(tmp, "dask"), args.resolution, "--scheduler",
                    cluster.scheduler_address)
        rows.append(("Dask LocalCluster, 2 workers", s))
    n = len(BATCH_MESHES)
    print(f"uos batch: {n} CGAL meshes at resolution {args.resolution}, {os.cpu_count()} CPUs")
    print(f"{'runner':<32} {'seconds':>8} {'files/min':>10}")
    for name, s in rows:
        print(f"{name:<32} {s:>8.2f} {60 * n / s:>10.1f}")


if __name__ == "__main__":
    main()
