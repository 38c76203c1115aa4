"""Union of spheres: convert meshes and volumes into sets of spheres (Ranjan 1996).

Every function takes and returns numpy arrays, releases the GIL while it computes, and
raises ``UosError`` (with what is wrong and with which input) instead of crashing.
``progress`` callbacks are called as ``progress(stage: str, fraction: float)``: ``fraction``
is the part of the whole call done, rising from 0 to 1 across its stages, and ``stage`` names
the step it is in (for example "mesh to level set", "delaunay", "winding number", "sight
lines", "cluster", "fit: select"). Returning ``False`` stops the work, which then raises
``Cancelled``.

The mesh routes, their names and defaults are the library's: ``routes()`` lists them,
``choose_mesh_route`` says which one a mesh takes, and ``convert_mesh`` forwards to it.
"""
from typing import Callable, Optional, Sequence, Tuple, List, Dict

import numpy as np
import numpy.typing as npt

ProgressFn = Callable[[str, float], Optional[bool]]

__version__: str

class UosError(RuntimeError):
    """Bad input or a failed step."""

class Cancelled(UosError):
    """The progress callback asked to stop."""

class ConvertResult:
    """What a conversion made and measured."""
    centers: npt.NDArray[np.float64]            # (N, 3) sphere centres, world units
    radii: npt.NDArray[np.float64]              # (N,)
    boundary_point_count: int
    delaunay_sphere_count: int                  # all finite tetrahedra
    removed_small: int                          # inside spheres dropped by min_radius
    voxel_size: float                           # voxel size used (0 for the vertex route)
    histogram_edges: npt.NDArray[np.float64]    # (bins + 1,)
    histogram_counts: npt.NDArray[np.uint64]    # (bins,)
    warnings: List[str]
    stage_seconds: Dict[str, float]
    boundary_points: npt.NDArray[np.float64]    # (K, 3); empty unless keep_boundary_points
    # scan and ray-cast routes (thesis 3.3, 3.4); 0 / "none" for the others
    four_dot_inside: int                        # spheres that passed the four-dot-product test
    removed_by_sight_lines: int                 # of those, removed by sight lines
    removed_by_view_rays: int                   # of those, removed by view rays
    verification: str                           # "view-rays", "sight-lines", "both" or "none"
    verification_delta: float                   # delta of the view rays (0 when they did not run)
    scan_spacing: float                         # the scan's sample spacing (given or estimated)
    view_count: int                             # views of the scan (ray-cast: directions)
    skin_spheres: int                           # spheres added behind points no kept sphere touched
    # winding route; 0 for the others
    shell_voxels: int                           # voxels inside shells made of sheets (surfaces that bound nothing)
    shell_thickness: float                      # the shells' thickness (0: no sheets)
    # convert_mesh: the route taken ("volume", "winding", "vertices", "raycast") and, for
    # source="auto", why (e.g. "closed mesh", "mesh not closed (12 border edges)"); "" otherwise
    route: str
    route_reason: str

def routes() -> List[Tuple[str, str]]:
    """(name, description) of every route, in menu order: "auto", "volume", "winding",
    "vertices", "raycast", "scan" (the last reads range scans: convert_scan)."""

def choose_mesh_route(
    vertices: npt.ArrayLike,          # (V, 3) float
    triangles: npt.ArrayLike,         # (T, 3) int; at least one
    *,
    source: str = "auto",             # a mesh route name (see routes())
) -> Tuple[str, str]:
    """(route, reason) the mesh takes: "auto" gives "volume" for a closed mesh ("closed mesh")
    and "winding" for any other ("mesh not closed (12 border edges)"); another mesh route is
    returned with reason "". Raises UosError for "scan", unknown names or a mesh without faces."""

def convert_mesh(
    vertices: npt.ArrayLike,          # (V, 3) float
    triangles: npt.ArrayLike,         # (T, 3) int
    *,
    source: str = "auto",             # "auto" (volume if closed, else winding), "volume" (level set,
                                      #  thesis 3.2), "winding" (winding-number level set: open,
                                      #  holed, soups, flipped), "vertices" (thesis 3.5) or
                                      #  "raycast" (thesis 3.4); see routes()
    voxel_size: float = 0.0,          # volume, winding: voxel size; raycast: ray spacing;
                                      #  0: longest bounding-box side / resolution
    resolution: int = 128,            # voxels (volume, winding) or rays (raycast) along the longest side
    views: int = 14,                  # raycast: view directions (see view_directions)
    verification: str = "auto",       # raycast: see convert_scan
    shell_thickness: float = 0.0,     # winding: sheets, raycast: surfaces seen from both sides
                                      #  become shells this thick; 0 = 2 voxels (2 x ray spacing);
                                      #  negative = none
    min_radius: float = 0.0,
    memory_limit_gb: float = 8.0,
    keep_boundary_points: bool = False,
    progress: Optional[ProgressFn] = None,
) -> ConvertResult:
    """Convert a world-space triangle mesh to a union of spheres by the route ``source``
    resolves to (ConvertResult.route and .route_reason say which and why)."""

def convert_vdb(
    path: str,
    *,
    grid: str = "",                   # "" = first scalar grid
    threshold: Optional[float] = None,  # None: 0 for level sets, 0.5 for fog
    inside: Optional[str] = None,     # "below" / "above"; None: from the grid class
    min_radius: float = 0.0,
    keep_boundary_points: bool = False,
    progress: Optional[ProgressFn] = None,
) -> ConvertResult:
    """Convert a scalar grid of a .vdb file (spheres in the file's world space)."""

def convert_dense(
    values: npt.ArrayLike,            # (nx, ny, nz) float32, value at voxel (i, j, k)
    *,
    voxel_size: float = 1.0,
    origin: Sequence[float] = (0.0, 0.0, 0.0),  # world position of voxel (0, 0, 0)
    threshold: float = 0.0,
    inside: str = "below",
    min_radius: float = 0.0,
    keep_boundary_points: bool = False,
    progress: Optional[ProgressFn] = None,
) -> ConvertResult:
    """Convert a dense voxel array (e.g. CT data) to a union of spheres."""

def convert_points(
    points: npt.ArrayLike,            # (N, 3)
    directions: npt.ArrayLike,        # (N, 3) outward normals / directions seen from
    *,
    min_radius: float = 0.0,
    keep_boundary_points: bool = False,
    progress: Optional[ProgressFn] = None,
) -> ConvertResult:
    """Points with view directions, classified by the four-dot-product test."""

class RangeScan:
    """Boundary points with the direction each was seen from (thesis 3.3).

    A point with view >= 0 was seen along a ray of that view (orthographic direction or
    scanner position), so the segment towards its viewer is empty; view == -1 means only a
    direction is known (an outward normal)."""
    points: npt.NDArray[np.float64]             # (N, 3)
    directions: npt.NDArray[np.float64]         # (N, 3) unit, from each point towards its viewer
    view: npt.NDArray[np.int32]                 # (N,) index into the views, or -1
    view_directions: npt.NDArray[np.float64]    # (K, 3) orthographic views (zero for scanners)
    view_positions: npt.NDArray[np.float64]     # (K, 3) scanner positions (zero for orthographic)
    view_has_position: npt.NDArray[np.bool_]    # (K,)
    spacing: float                              # sample spacing delta; 0 when unknown
    def __init__(
        self,
        points: npt.ArrayLike,                  # (N, 3)
        directions: Optional[npt.ArrayLike] = None,  # (N, 3); None needs scanner
        *,
        scanner: Optional[Sequence[float]] = None,   # one scanner position for every point
        view: Optional[npt.ArrayLike] = None,        # (N,) int, index into view_directions
        view_directions: Optional[npt.ArrayLike] = None,  # (K, 3) orthographic views
        spacing: float = 0.0,
    ) -> None: ...
    def __len__(self) -> int: ...

def view_directions(count: int) -> npt.NDArray[np.float64]:
    """(count, 3) unit directions: cube faces (6), + corners (14), + edges (26), else Fibonacci."""

def ray_cast_mesh(
    vertices: npt.ArrayLike,          # (V, 3) float, world space
    triangles: npt.ArrayLike,         # (T, 3) int
    *,
    views: int = 14,
    resolution: int = 128,            # rays along the longest bounding-box side
    spacing: float = 0.0,             # distance between rays; 0: from resolution
    shell_thickness: float = 0.0,     # surfaces seen from both sides become shells this thick;
                                      #  0 = 2 x spacing; negative = none
    progress: Optional[ProgressFn] = None,
) -> RangeScan:
    """First hits of parallel rays from each view direction (thesis 3.4), CGAL AABB tree."""

def convert_scan(
    scan: RangeScan,
    *,
    source: str = "auto",             # "auto"/"scan": the scan route (thesis 3.3); "winding": the
                                      #  points' own winding number (normals fitted to points that
                                      #  have view directions only); .route says which
    verification: str = "auto",       # scan: "auto" (sight lines, + view rays when spacing is known),
                                      #  "view-rays", "sight-lines", "both", "none" ("view rays",
                                      #  "view_rays" are read too)
    delta: float = 0.0,               # view rays: a hit needs a point this close; 0: 2 x spacing
    tolerance: float = 0.0,           # sight lines: penetration that counts; 0: spacing / 20
    views: int = 14,                  # view rays for points without views (normals)
    voxel_size: float = 0.0,          # winding: voxel size; 0: from resolution
    resolution: int = 128,            # winding: voxels along the longest bounding-box side
    shell_thickness: float = 0.0,     # winding: sheets of points become shells this thick; 0: 2 voxels; < 0: none
    min_radius: float = 0.0,
    memory_limit_gb: float = 8.0,     # winding: refuse voxel sizes estimated to need more
    keep_boundary_points: bool = False,
    progress: Optional[ProgressFn] = None,
) -> ConvertResult:
    """Scan route (thesis 3.3): four-dot-product test, then verification."""

def read_point_cloud(path: str) -> RangeScan:
    """A point-cloud PLY: x y z with nx ny nz, view_x view_y view_z, or a
    'comment scanner_position X Y Z' header line; 'comment scan_spacing D' gives delta."""

def write_point_cloud(path: str, scan: RangeScan, *, ascii: bool = False) -> None:
    """Write a scan as a point-cloud PLY (temporary file, then rename)."""

def is_point_cloud_ply(path: str) -> bool:
    """True for a PLY with vertices but no faces and no radius property."""

class SimplifyResult:
    """A simplified sphere set and what it guarantees."""
    centers: npt.NDArray[np.float64]            # (M, 3)
    radii: npt.NDArray[np.float64]              # (M,)
    cluster: npt.NDArray[np.int64]              # (N,) cluster of each input sphere (index into the
                                                #  clusters before redundant ones were removed); empty for a fit
    sigma: float                                # the sphericity reached (count mode: the one found;
                                                #  tolerance mode: the smallest over the clusters); 0 for a fit
    error_bound: float                          # Observation 3: the simplification adds at most this
                                                #  to the input's error (inf for a non-conservative fit)
    redundant_removed: int                      # spheres dropped because they added no volume
    hausdorff: float                            # fit only: two-sided Hausdorff to the mesh (nan otherwise)
    mean_distance: float                        # fit only: mean two-sided distance to the mesh (nan otherwise)
    worst_gap: float                            # fit only: bound on how far the mesh's solid lies outside the
                                                #  union (0 when cover_certified; nan for a simplification)
    worst_protrusion: float                     # fit only: how far the union reaches outside the solid (nan otherwise)
    cover_certified: bool                       # fit only: the conservative fit's cover of the solid is proven

def simplify(
    centers: npt.ArrayLike, radii: npt.ArrayLike, *,
    sphericity: Optional[float] = None,         # exactly one of sphericity / tolerance / count
    tolerance: Optional[float] = None,          # absolute error tolerance, world units (thesis 4.2.4)
    count: Optional[int] = None,                # target sphere count (reached exactly or within 1%)
    remove_redundant: bool = True,              # thesis 4.2.3 (power diagram)
    progress: Optional[ProgressFn] = None,      # stages "cluster", "redundant"
) -> SimplifyResult:
    """Sphericity clustering (thesis 4.2.2). The result's union contains the input's."""

def fit_spheres(
    centers: npt.ArrayLike, radii: npt.ArrayLike,   # the dense spheres of the mesh (candidates)
    vertices: npt.ArrayLike, triangles: npt.ArrayLike,  # the source mesh (closed), world units
    count: int, *,
    conservative: bool = False,                 # True: the union must contain the mesh's solid
    progress: Optional[ProgressFn] = None,      # stages "fit: select", "fit: refine", "fit: conservative"
) -> SimplifyResult:
    """Budget fit: choose and refine `count` spheres that minimise the two-sided Hausdorff and
    mean distance to the mesh surface."""

def cluster_by_sphericity(
    centers: npt.ArrayLike, radii: npt.ArrayLike, *, sphericity: float,
    progress: Optional[ProgressFn] = None,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.uint32], float]:
    """Sphericity clustering alone (thesis 4.2.2, no redundancy removal). Returns (centers,
    radii, cluster index of each input sphere, Observation-3 bound 2 r_max (1 - s) / s)."""

def redundant_spheres(centers: npt.ArrayLike, radii: npt.ArrayLike) -> npt.NDArray[np.int64]:
    """Indices (ascending) of the spheres that add no volume (thesis 4.2.3)."""

class UnionMeasures:
    volume: float
    area: float
    centroid: npt.NDArray[np.float64]           # (3,)
    inertia: npt.NDArray[np.float64]            # (3, 3) about the centroid, unit density
    relative_accuracy: float                    # stated bound on the relative error (exact method with a 1e-9 jitter: 1e-8)

def measure_union(centers: npt.ArrayLike, radii: npt.ArrayLike, *, relative_accuracy: float = 1e-4,
                  progress: Optional[ProgressFn] = None) -> UnionMeasures:
    """Volume, area, centre of mass and inertia tensor of the union."""

class SurfaceDistance:
    hausdorff: float                            # two-sided
    mean: float
    union_to_mesh: float
    mesh_to_union: float
    accuracy: float                             # each value is within about this of the exact one
    far_spheres: npt.NDArray[np.uint32]         # with far_distance > 0: the stray spheres

def surface_distance(centers: npt.ArrayLike, radii: npt.ArrayLike, vertices: npt.ArrayLike,
                     triangles: npt.ArrayLike, *, spacing: float = 0.0,
                     far_distance: float = 0.0) -> SurfaceDistance:
    """Two-sided Hausdorff and mean distance between the union's surface and a mesh, by
    sampling both at `spacing` (0: 1/500 of the mesh's bounding-box diagonal, coarser when the
    spheres' total area would need over ~4 million samples; `.accuracy` is the spacing used).
    With far_distance > 0, `.far_spheres` lists the spheres (stray spheres) whose part of the
    union's surface reaches farther than far_distance from the mesh."""

class VolumeOverlap:
    mesh_volume: float
    union_volume: float
    intersection: float
    iou: float
    accuracy: float

def volume_overlap(centers: npt.ArrayLike, radii: npt.ArrayLike, vertices: npt.ArrayLike,
                   triangles: npt.ArrayLike, *, cell_size: float = 0.0) -> VolumeOverlap:
    """Volume IoU of the union and the closed mesh's solid, on a grid (0: 1/256 of the bounds)."""

def read_mesh(path: str) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.uint32]]:
    """Read a mesh file (.obj .off .ply .stl; .gltf .glb .fbx .dae .3ds through Assimp, node transforms and units applied, meshes merged) as (vertices (V,3), triangles (T,3))."""

def mesh_file_extensions() -> List[str]:
    """The extensions read_mesh reads (lower case, with the dot)."""

def set_thread_limit(count: int) -> None:
    """Let the library use at most ``count`` threads in this process (0: no limit, one per CPU).
    Processes sharing a machine (``uos batch``'s pool) each take their share."""

def thread_limit() -> int:
    """The threads the library may use now."""

def read_spheres(path: str) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Read a sphere PLY (ascii or binary) as (centers (N,3), radii (N,))."""

def write_spheres(path: str, centers: npt.ArrayLike, radii: npt.ArrayLike, *, ascii: bool = False) -> None:
    """Write a sphere PLY: float x, y, z, radius per vertex (binary little-endian by default)."""

def write_link_spheres(path: str, links: Sequence[Dict[str, object]], name: str = "spheres",
                       source_urdf: str = "") -> None:
    """Write the sphere sets of a tree of links (a robot, parented objects); the extension picks
    the format: .urdf (one <collision> sphere per sphere; with ``source_urdf``, that robot's text
    with the listed links' collisions replaced and everything else kept; else a new robot named
    ``name``), .yaml/.yml (cuRobo's ``collision_spheres:``), .xml/.mjcf (a MuJoCo model named
    ``name``: nested bodies, hinge/slide joints, sphere geoms), .json (every field below).
    Written through a temporary file renamed into place.

    Each link is a dict: ``name`` (str, unique) and optionally ``parent`` (another link's name;
    absent or "" for a root), ``origin`` (4x4 rigid transform: the link frame in its parent's
    frame, a root's in the world), ``centers`` (N, 3) and ``radii`` (N,) in the link frame,
    ``joint`` (name; default "<name>_joint"), ``joint_type`` ("fixed" (default), "revolute",
    "continuous", "prismatic", "floating", "planar"), ``axis`` (3, in the link frame), ``lower``
    / ``upper`` (limits), ``worst_gap``, ``worst_protrusion``, ``diagonal``, ``seconds`` (floats
    for the JSON). Raises UosError naming the file for an unknown extension or key, a bad path,
    repeated names, a parent that is not a link, a cycle, a non-rigid origin or a bad sphere."""

def vdb_grids(path: str) -> List[Tuple[str, str]]:
    """(name, type) of every grid in a .vdb file."""

def mesh_to_vdb(path: str, vertices: npt.ArrayLike, triangles: npt.ArrayLike, *,
                voxel_size: float, grid: str = "surface") -> None:
    """Write the narrow-band level set of a mesh to a .vdb file."""

def dense_to_vdb(path: str, values: npt.ArrayLike, *, voxel_size: float = 1.0,
                 origin: Sequence[float] = (0.0, 0.0, 0.0), grid: str = "density",
                 background: float = 0.0, level_set: bool = False) -> None:
    """Write a dense array as a .vdb grid (fog unless level_set)."""

def radius_histogram(radii: npt.ArrayLike, bins: int = 32) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.uint64]]:
    """(edges (bins+1,), counts (bins,)) of the radii."""

def mesh_topology(vertices: npt.ArrayLike, triangles: npt.ArrayLike) -> Dict[str, object]:
    """{'closed': bool, 'components': int, 'border_edges': int, 'is_polygon_mesh': bool}."""

# ---- Matching (thesis ch. 6) -------------------------------------------------------------
# Shared keyword arguments of the matching functions:
#   weights=(wp, ws, wf): position, size and feature weights, each in [0, 1], not all 0;
#     the sphere distance is wp*dp/4 + ws*ds/0.25 + wf*df/16 in the normalised frame.
#   alignment: "moments" (centres of mass, principal axes, enclosing diameters) or "keep"
#     (keep the objects' own orientation: centres of mass and diameters only).
#   iterations: extra rounds of match + rigid registration in the normalised frame.
#   segmentation: guide the matching by parts (segment_spheres) so spheres stay in matched parts.
SphereModel = Tuple[npt.ArrayLike, npt.ArrayLike]   # (centers (N, 3), radii (N,))

class SphereMatch:
    """The correspondence between the spheres of A and B."""
    pairs: npt.NDArray[np.int64]        # (P, 2): (index in A, index in B); P = max(len(A), len(B))
    cost: npt.NDArray[np.float64]       # (P,) normalised distance of each pair, normally in [0, 3] (no part penalty)
    rotations: npt.NDArray[np.float64]  # (P, 4) each pair's local rotation A -> B, quaternion (w, x, y, z)
    optimal_pairs: int                  # the first optimal_pairs rows are the optimal matching
    optimal_cost: float                 # its total cost (the minimum over all matchings)
    shape_distance: float               # mean cost over all pairs
    alignment: npt.NDArray[np.float64]  # (4, 4) similarity taking A onto B used for matching
    iterations: int

def sphere_features(centers: npt.ArrayLike, radii: npt.ArrayLike) -> Tuple[
        npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """Per sphere: arms (N, 4, 3) (zero for missing), arm lengths (N, 4), present arm count (N,)."""

def feature_distance(arms_a: npt.ArrayLike, lengths_a: npt.ArrayLike, present_a: int,
                     arms_b: npt.ArrayLike, lengths_b: npt.ArrayLike, present_b: int
                     ) -> Tuple[float, npt.NDArray[np.float64]]:
    """Spring-energy distance between two features (arms (4, 3), lengths (4,)) and the
    minimising rotation (3, 3)."""

def segment_spheres(centers: npt.ArrayLike, radii: npt.ArrayLike, *,
                    skinny_angle: float = 150.0, min_part_size: int = 3) -> npt.NDArray[np.int64]:
    """Part label of every sphere (thesis 6.3.2)."""

def match_spheres(a_centers: npt.ArrayLike, a_radii: npt.ArrayLike,
                  b_centers: npt.ArrayLike, b_radii: npt.ArrayLike, *,
                  weights: Tuple[float, float, float] = (1.0, 1.0, 1.0),
                  alignment: str = "moments", iterations: int = 0,
                  segmentation: bool = False) -> SphereMatch: ...

class Registration:
    """A transform taking A onto B."""
    matrix: npt.NDArray[np.float64]     # (4, 4), column vectors: x_B = M @ (x_A, 1)
    iterations: int
    rms: float                          # RMS distance of the closest `trim` of the final matched centres
    converged: bool
    shape_distance: float               # of the last matching
    match: SphereMatch

def register_spheres(a_centers: npt.ArrayLike, a_radii: npt.ArrayLike,
                     b_centers: npt.ArrayLike, b_radii: npt.ArrayLike, *,
                     kind: str = "similarity",           # "rigid", "similarity" or "affine"
                     weights: Tuple[float, float, float] = (1.0, 0.0, 0.0),  # position-led
                     alignment: str = "moments", max_iterations: int = 20,
                     trim: float = 0.5,                  # fit to the closest half of the pairs
                     segmentation: bool = False) -> Registration:
    """Start from the moments alignment, then repeat match + least-squares fit (to the
    closest `trim` of the optimal pairs; a similarity's scale is Horn's symmetric one)."""

def shape_distance(a_centers: npt.ArrayLike, a_radii: npt.ArrayLike,
                   b_centers: npt.ArrayLike, b_radii: npt.ArrayLike, *,
                   weights: Tuple[float, float, float] = (1.0, 1.0, 1.0),
                   alignment: str = "moments", iterations: int = 0,
                   segmentation: bool = False) -> float: ...

def distance_matrix(models: Sequence[SphereModel], *,
                    weights: Tuple[float, float, float] = (1.0, 1.0, 1.0),
                    alignment: str = "moments", iterations: int = 0, segmentation: bool = False,
                    progress: Optional[ProgressFn] = None) -> npt.NDArray[np.float64]:
    """(M, M) symmetric shape distances, zero diagonal."""

class Morph:
    """Tracks through K key models: track j is one sphere of every key."""
    key_centers: npt.NDArray[np.float64]  # (K, T, 3)
    key_radii: npt.NDArray[np.float64]    # (K, T)
    path_center: npt.NDArray[np.float64]  # (K-1, T, 3) screw path of segment s:
    path_axis: npt.NDArray[np.float64]    # (K-1, T, 3)   p(t) = center + Rot(axis, t*angle)(from - center)
    path_angle: npt.NDArray[np.float64]   # (K-1, T)                 + t*pitch*axis
    path_pitch: npt.NDArray[np.float64]   # (K-1, T)
    shape_distance: npt.NDArray[np.float64]  # (K-1,)
    def interpolate(self, factor: float) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(centers (T, 3), radii (T,)) at factor in [0, 1] over the whole chain."""

def build_morph(models: Sequence[SphereModel], *,
                path: str = "straight",              # "straight" or "arc"
                weights: Tuple[float, float, float] = (1.0, 1.0, 1.0),
                alignment: str = "moments", iterations: int = 0, segmentation: bool = False,
                progress: Optional[ProgressFn] = None) -> Morph: ...

# ---- Surfaces (thesis 2.2.4) --------------------------------------------------------------
def union_mesh(centers: npt.ArrayLike, radii: npt.ArrayLike, *, voxel_size: float = 0.0,
               adaptivity: float = 0.0, progress: Optional[ProgressFn] = None
               ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """(vertices (V, 3), triangles (T, 3)): the union's closed surface, oriented outward
    (OpenVDB ParticlesToLevelSet, then volumeToMesh; within a voxel of the union). voxel_size
    0 picks 1/200 of the bounding diagonal. Stages "rasterize", "mesh"."""

def blobby_mesh(centers: npt.ArrayLike, radii: npt.ArrayLike, blend: float, *,
                voxel_size: float = 0.0, adaptivity: float = 0.0,
                progress: Optional[ProgressFn] = None
                ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """(vertices, triangles): the blobby surface F = 1/2 of Wyvill soft objects, one per sphere
    with radius of influence r + blend (> 0, at least 1e-6 of the largest radius), weighted so a lone sphere's surface is itself.
    Stages "field", "mesh"."""
