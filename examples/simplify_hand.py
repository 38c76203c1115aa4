"""Simplify CGAL's hand three ways and compare: thesis clustering, budget fit, conservative fit.

    PYTHONPATH=build/python /usr/bin/python3 examples/simplify_hand.py [--count 48] [--out DIR]

Converts ``data/meshes/hand.off`` (from libcgal-dev's data tarball) to a dense union of spheres,
then prints, for each simplification, the sphere count, the stated error bound, the measured
two-sided Hausdorff and mean distance to the mesh (as % of its bounding-box diagonal), the
volume IoU and the union's volume. With ``--out`` the sphere sets are written as PLY files
(``uos stats FILE --mesh hand.off`` measures them again; Blender's add-on shows them).
"""
import argparse
import os
import tarfile
import tempfile
import time

import numpy as np
import uos

CGAL_DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=48, help="spheres for the fits and the count mode (default 48)")
    ap.add_argument("--out", help="folder to write the sphere sets to")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp()
    with tarfile.open(CGAL_DATA) as tar:
        tar.extract("data/meshes/hand.off", tmp)
    v, t = uos.read_mesh(os.path.join(tmp, "data/meshes/hand.off"))
    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    t0 = time.time()
    dense = uos.convert_mesh(v, t, resolution=64)
    print(f"dense: {len(dense.radii)} spheres in {time.time() - t0:.2f} s")

    runs = {
        "sphericity 0.95": lambda: uos.simplify(dense.centers, dense.radii, sphericity=0.95),
        f"count {args.count}": lambda: uos.simplify(dense.centers, dense.radii, count=args.count),
        f"fit {args.count}": lambda: uos.fit_spheres(dense.centers, dense.radii, v, t, args.count),
        f"fit {args.count} conservative": lambda: uos.fit_spheres(dense.centers, dense.radii, v, t, args.count,
                                                                  conservative=True),
    }
    print(f"{'run':28} {'spheres':>7} {'bound %':>8} {'Hausdorff %':>11} {'mean %':>7} {'IoU':>6} {'volume':>8} {'s':>5}")
    for name, run in runs.items():
        t0 = time.time()
        s = run()
        seconds = time.time() - t0
        d = uos.surface_distance(s.centers, s.radii, v, t)
        iou = uos.volume_overlap(s.centers, s.radii, v, t).iou
        volume = uos.measure_union(s.centers, s.radii).volume
        bound = 100 * s.error_bound / diag if np.isfinite(s.error_bound) else float("nan")
        print(f"{name:28} {len(s):7d} {bound:8.2f} {100 * d.hausdorff / diag:11.2f} {100 * d.mean / diag:7.3f} "
              f"{iou:6.3f} {volume:8.4f} {seconds:5.2f}")
        if args.out:
            os.makedirs(args.out, exist_ok=True)
            uos.write_spheres(os.path.join(args.out, name.replace(" ", "_") + ".ply"), s.centers, s.radii)


if __name__ == "__main__":
    main()
