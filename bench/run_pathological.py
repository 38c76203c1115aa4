#!/usr/bin/env python3
"""Bench of issue 14, item 6: the sphere-set commands on pathological sets (after
scripts/build.sh). Prints seconds and peak memory per command on 100,000 identical spheres,
1,000 collinear spheres (against their shifted copy and against a random set) and a random
set of the same size for comparison. Before the fixes: `simplify` of the identical set
overflowed the stack after 26 s, `mesh` ran for over 60 s, `match` of collinear sets took
26 s (80 times a random set's time).

Usage: /usr/bin/python3 bench/run_pathological.py [BUILD_DIR]
"""
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

BUILD = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("UOS_BUILD_DIR", "build"))
sys.path.insert(0, os.path.join(BUILD, "python"))
import uos  # noqa: E402

CLI = os.path.join(BUILD, "bin", "uos")


def collinear(n, seed, shift=0.0):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, 10.0, n)) + shift
    d = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    return t[:, None] * d, rng.uniform(0.1, 0.3, n)


def random_set(n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.0, 10.0, (n, 3)), rng.uniform(0.3, 0.8, n)


def timed(args):
    """Seconds, peak resident MB of the child and its exit status and stderr, for one CLI run."""
    t0 = time.perf_counter()
    child = subprocess.Popen([CLI, *map(str, args)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    err = child.stderr.read()
    _, status, usage = os.wait4(child.pid, 0)
    child.returncode = os.waitstatus_to_exitcode(status)
    return time.perf_counter() - t0, usage.ru_maxrss / 1024.0, child.returncode, err


def main():
    with tempfile.TemporaryDirectory() as d:
        files = {}

        def write(name, c, r):
            files[name] = os.path.join(d, name + ".ply")
            uos.write_spheres(files[name], c, r)

        write("identical", np.tile([1.0, 2.0, 3.0], (100_000, 1)), np.full(100_000, 0.5))
        write("collinear", *collinear(1000, 4))
        write("collinear_shifted", *collinear(1000, 4, shift=0.5))
        write("random", *random_set(1000, 7))
        write("random_b", *random_set(1000, 8))
        rows = [
            ("simplify", "100,000 identical", ["simplify", files["identical"], "-o", os.path.join(d, "s.ply"), "-q"]),
            ("simplify --count 1", "100,000 identical",
             ["simplify", files["identical"], "-o", os.path.join(d, "s1.ply"), "--count", "1", "-q"]),
            ("stats", "100,000 identical", ["stats", files["identical"]]),
            ("mesh", "100,000 identical", ["mesh", files["identical"], "-o", os.path.join(d, "m.ply"), "-q"]),
            ("match", "1,000 collinear x shifted copy", ["match", files["collinear"], files["collinear_shifted"]]),
            ("match", "1,000 collinear x 1,000 random", ["match", files["collinear"], files["random"]]),
            ("match", "1,000 random x 1,000 random", ["match", files["random"], files["random_b"]]),
            ("simplify", "1,000 collinear", ["simplify", files["collinear"], "-o", os.path.join(d, "c.ply"), "-q"]),
            ("mesh", "1,000 collinear", ["mesh", files["collinear"], "-o", os.path.join(d, "cm.ply"), "-q"]),
        ]
        print(f"machine: {os.cpu_count()} cores")
        print(f"{'command':<20} {'input':<32} {'seconds':>8} {'peak MB':>8}  result")
        for command, what, args in rows:
            seconds, peak, code, err = timed(args)
            result = "ok" if code == 0 else "error: " + (err.strip().splitlines() or ["?"])[-1][:70]
            print(f"{command:<20} {what:<32} {seconds:8.2f} {peak:8.0f}  {result}")


if __name__ == "__main__":
    main()
