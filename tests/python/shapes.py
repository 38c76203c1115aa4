"""Small meshes and volumes built with numpy for the tests."""
import numpy as np

# Outward-facing (counter-clockwise seen from outside) triangles of the cube whose
# vertices are indexed by bits (x, y, z) -> 4x + 2y + z.
_CUBE_TRIANGLES = np.array(
    [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
     [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]],
    dtype=np.int64,
)


def box(lo=(-0.5, -0.5, -0.5), hi=(0.5, 0.5, 0.5)):
    """Closed, outward-oriented triangle mesh of an axis-aligned box."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    bits = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    return lo + bits * (hi - lo), _CUBE_TRIANGLES.copy()


def icosphere(subdivisions=3, radius=1.0, center=(0.0, 0.0, 0.0)):
    """Closed, outward-oriented triangle mesh of a sphere (vertices exactly on it)."""
    t = (1 + 5 ** 0.5) / 2
    verts = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
             [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    faces = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
             [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
             [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    verts = [np.asarray(v, float) / np.linalg.norm(v) for v in verts]
    for _ in range(subdivisions):
        cache = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = verts[a] + verts[b]
                verts.append(m / np.linalg.norm(m))
                cache[key] = len(verts) - 1
            return cache[key]

        new = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        faces = new
    v = np.array(verts) * radius + np.asarray(center, float)
    return v, np.array(faces, dtype=np.int64)


def box_signed_distance(points, lo, hi):
    """Signed distance of points to an axis-aligned box (negative inside)."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    c = (lo + hi) / 2
    h = (hi - lo) / 2
    q = np.abs(points - c) - h
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(q.max(axis=1), 0.0)
    return outside + inside


def sphere_sdf(n, radius, voxel_size=1.0, origin=(0.0, 0.0, 0.0), center=None):
    """(n, n, n) float32 signed distance of a sphere, value at origin + voxel_size * (i, j, k)."""
    origin = np.asarray(origin, float)
    idx = np.arange(n, dtype=float)
    X, Y, Z = np.meshgrid(*(origin[a] + voxel_size * idx for a in range(3)), indexing="ij")
    if center is None:
        center = origin + voxel_size * (n - 1) / 2.0
    center = np.asarray(center, float)
    d = np.sqrt((X - center[0]) ** 2 + (Y - center[1]) ** 2 + (Z - center[2]) ** 2) - radius
    return d.astype(np.float32), center
