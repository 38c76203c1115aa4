"""Ray-cast CGAL's meshes with holes and a simulated triangle soup into unions of spheres.

    /usr/bin/python3 examples/open_meshes.py [--resolution 64] [--views 14]

The level-set route refuses these meshes (their holes let the flood fill in); the ray-cast
route (thesis 3.4) casts rays from --views directions, keeps each ray's first hit, and runs
the four-dot-product test and its verification (3.3). For each mesh it prints the points,
the spheres, what the verification removed and the two-sided Hausdorff distance to the mesh
in ray spacings. Needs the built module (``$UOS_BUILD_DIR/python``, default ``<repo>/build``)
and Debian's libcgal-demo data.
"""

import argparse
import os
import sys
import tarfile
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.abspath(os.environ.get("UOS_BUILD_DIR", os.path.join(REPO, "build"))),
                                "python"))
import numpy as np  # noqa: E402
import uos  # noqa: E402

CGAL_DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"
MESHES = ("holes.off", "elephant-with-holes.off", "cube-ouvert.off")


def soup(vertices, triangles, seed=1):
    """The triangles shuffled, half of them flipped, sharing no vertex."""
    rng = np.random.default_rng(seed)
    tris = vertices[triangles][rng.permutation(len(triangles))]
    flip = rng.random(len(tris)) < 0.5
    tris[flip] = tris[flip][:, [0, 2, 1]]
    return tris.reshape(-1, 3), np.arange(3 * len(tris)).reshape(-1, 3)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--resolution", type=int, default=64, help="rays on the longest side (default 64)")
    parser.add_argument("--views", type=int, default=14, help="view directions (default 14)")
    args = parser.parse_args()
    if not os.path.isfile(CGAL_DATA):
        sys.exit(f"{CGAL_DATA} is missing: apt-get install libcgal-demo")
    with tempfile.TemporaryDirectory() as tmp:
        with tarfile.open(CGAL_DATA) as tar:
            for name in MESHES + ("bunny00.off",):
                tar.extract(f"data/meshes/{name}", tmp)
        models = [(name, *uos.read_mesh(os.path.join(tmp, "data", "meshes", name))) for name in MESHES]
        bunny = uos.read_mesh(os.path.join(tmp, "data", "meshes", "bunny00.off"))
        models.append(("bunny00.off as a soup", *soup(*bunny)))
        for name, v, t in models:
            r = uos.convert_mesh(v, t, source="raycast", resolution=args.resolution, views=args.views)
            h = r.voxel_size
            reference = bunny if "soup" in name else (v, t)
            d = uos.surface_distance(r.centers, r.radii, *reference, far_distance=3 * h)
            print(f"{name}: {r.boundary_point_count} points -> {len(r)} spheres "
                  f"(four-dot {r.four_dot_inside}, -{r.removed_by_sight_lines} sight lines, "
                  f"-{r.removed_by_view_rays} view rays, +{r.skin_spheres} skin); Hausdorff {d.hausdorff / h:.2f} "
                  f"ray spacings (measured at {d.accuracy / h:.2f}), {len(d.far_spheres)} spheres beyond 3 spacings")


if __name__ == "__main__":
    main()
