"""Match CGAL's hand, knot and bunny: shape distances, a registration and a morph.

    PYTHONPATH=build/python /usr/bin/python3 examples/match_shapes.py [--count 200] [--out DIR]

Converts ``hand.off``, ``knot1.off`` and ``bunny00.off`` (from libcgal-dev's data tarball) and
fits each to ``--count`` spheres, then prints
  1. the matrix of normalised shape distances (thesis 6.4.2), with a noisy copy of the hand;
  2. the similarity registering the hand onto a randomly moved, separately converted copy,
     against the truth (thesis 6.4.1);
  3. a morph hand -> knot -> bunny: its track count and shape distances per segment.
With ``--out`` the sphere sets and 24 morph frames are written as PLY files (``uos morph`` writes
the same frames from the command line; the add-on's Morph Between Objects plays them in Blender).
"""
import argparse
import os
import tarfile
import tempfile

import numpy as np
import uos

CGAL_DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"


def rotation(angle, axis):
    """Rodrigues' rotation matrix."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def fitted(v, t, count):
    dense = uos.convert_mesh(v, t, resolution=64)
    fit = uos.fit_spheres(dense.centers, dense.radii, v, t, count)
    return fit.centers, fit.radii


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=200, help="spheres per model (default 200)")
    ap.add_argument("--out", help="folder to write the sphere sets and morph frames to")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp()
    meshes = {}
    with tarfile.open(CGAL_DATA) as tar:
        for name in ("hand", "knot1", "bunny00"):
            tar.extract(f"data/meshes/{name}.off", tmp)
            meshes[name] = uos.read_mesh(os.path.join(tmp, f"data/meshes/{name}.off"))[:2]
    models = {name: fitted(v, t, args.count) for name, (v, t) in meshes.items()}

    v, t = meshes["hand"]
    rng = np.random.default_rng(1)
    noisy = v + rng.normal(scale=0.005 * (v.max(0) - v.min(0)).min(), size=v.shape)
    models["noisy hand"] = fitted(noisy, t, args.count)
    names = list(models)
    d = uos.distance_matrix([models[n] for n in names])
    print("shape distances (0 = same shape, at most 3):")
    print(" " * 12 + "".join(f"{n:>12}" for n in names))
    for i, n in enumerate(names):
        print(f"{n:>12}" + "".join(f"{x:12.4f}" for x in d[i]))

    truth = np.eye(4)
    truth[:3, :3] = 1.3 * rotation(0.9, (1, -2, 0.5))
    truth[:3, 3] = (0.2, 0.1, -0.3)
    moved = fitted(v @ truth[:3, :3].T + truth[:3, 3], t, args.count)
    reg = uos.register_spheres(*models["hand"], *moved, kind="similarity")
    lin = reg.matrix[:3, :3]
    scale = np.cbrt(np.linalg.det(lin))
    cos = (np.trace((lin / scale).T @ (truth[:3, :3] / 1.3)) - 1) / 2
    print(f"\nregistration after {reg.iterations} fits: rotation off by "
          f"{np.degrees(np.arccos(np.clip(cos, -1, 1))):.2f} deg, scale {scale:.4f} (truth 1.3)")
    print(np.array2string(reg.matrix, precision=4, suppress_small=True))

    morph = uos.build_morph([models["hand"], models["knot1"], models["bunny00"]], path="arc")
    print(f"\nmorph hand -> knot -> bunny: {len(morph)} tracks, shape distances per segment "
          + ", ".join(f"{x:.4f}" for x in morph.shape_distance))
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        for name, (c, r) in models.items():
            uos.write_spheres(os.path.join(args.out, name.replace(" ", "_") + ".ply"), c, r)
        for k in range(24):
            c, r = morph.interpolate(k / 23)
            uos.write_spheres(os.path.join(args.out, f"morph_{k:04d}.ply"), c, r)
        print(f"wrote the models and 24 morph frames to {args.out}")


if __name__ == "__main__":
    main()
