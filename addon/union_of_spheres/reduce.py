# SPDX-License-Identifier: GPL-3.0-or-later
"""Options and calls for making a sphere set smaller: ``uos.simplify`` and ``uos.fit_spheres``.

Shared by the Simplify operator and the Convert operator's "Simplify" step. No
geometry here: the options are turned into one ``uos`` call, whose result is
returned as a :class:`Reduction`. Every array is in world space.
"""

import math
from dataclasses import dataclass

import numpy as np

from bpy.props import BoolProperty, FloatProperty, IntProperty

# (identifier, name, description) of the reduction modes; Convert adds 'NONE' in front.
MODE_ITEMS = (
    ('SPHERICITY', "Sphericity",
     "Merge spheres into clusters whose sphericity is at least Sphericity "
     "(thesis 4.2.2); the union of the result contains the original union"),
    ('TOLERANCE', "Tolerance",
     "Merge spheres as long as the added error stays within Tolerance (world units, "
     "thesis 4.2.4); the union of the result contains the original union"),
    ('COUNT', "Count",
     "Merge spheres until about Count remain (within 1%); the union of the result "
     "contains the original union"),
    ('FIT', "Fit",
     "Choose and refine Count spheres that best match the source mesh's surface "
     "(two-sided Hausdorff and mean distance); may leave parts of the solid uncovered"),
    ('FIT_CONSERVATIVE', "Fit (Conservative)",
     "Like Fit, but the union must contain the source mesh's solid"),
)
FIT_MODES = {'FIT', 'FIT_CONSERVATIVE'}
NONE_ITEM = ('NONE', "None", "Keep every sphere the conversion makes")


class ReductionError(Exception):
    """A problem with the reduction options for one object, reported as is."""


@dataclass
class Reduction:
    """The result of one reduction, in world space."""

    mode: str
    value: float  # the sphericity, tolerance or count asked for
    centers: object  # (M, 3) float64
    radii: object  # (M,) float64
    input_count: int
    sigma: float  # 0 for a fit
    error_bound: float  # world units; inf when uos states none (fits)
    redundant_removed: int
    hausdorff: float  # world units; nan unless a fit
    mean_distance: float  # world units; nan unless a fit
    # A fit's cover of the source solid (world units; nan unless a fit, or from an older uos):
    worst_gap: float = math.nan  # bound on how far the solid lies outside the union
    worst_protrusion: float = math.nan  # how far the union reaches outside the solid
    cover_certified: bool = False
    diagonal: float = math.nan  # the source mesh's bounding-box diagonal (for the % figures)


class ReductionProperties:
    """Operator properties of a reduction (mixed into operators; the mode is theirs)."""

    sphericity: FloatProperty(
        name="Sphericity",
        description="Spheres are merged into clusters whose largest radius is at least this "
                    "fraction of the radius of the sphere enclosing the cluster (thesis 4.2.2). "
                    "1 merges only duplicates; lower values give fewer, larger spheres",
        default=0.95, min=0.001, max=1.0, soft_min=0.5, precision=3,
    )
    tolerance: FloatProperty(
        name="Tolerance",
        description="Largest distance the merged union may reach beyond the original union "
                    "(world units; the error bound of Observation 3, thesis 4.2.4)",
        default=0.02, min=1e-9, soft_min=1e-4, soft_max=1.0,
        precision=4, subtype='DISTANCE', unit='LENGTH',
    )
    count: IntProperty(
        name="Count",
        description="Count: the number of spheres to keep (exactly, or within 1% when no "
                    "sphericity gives it exactly). Fit (shown as Budget): the exact number of "
                    "spheres the fit makes",
        default=500, min=1, soft_max=100000,
    )
    remove_redundant: BoolProperty(
        name="Remove Redundant",
        description="After merging, delete spheres that add no volume to the union "
                    "(thesis 4.2.3; not used by the fit modes)",
        default=True,
    )

    def draw_reduction(self, layout, mode):
        """Draw the value that belongs to ``mode`` and Remove Redundant."""
        if mode == 'SPHERICITY':
            layout.prop(self, "sphericity")
        elif mode == 'TOLERANCE':
            layout.prop(self, "tolerance")
        elif mode == 'COUNT':
            layout.prop(self, "count")
        elif mode in FIT_MODES:
            layout.prop(self, "count", text="Budget")  # a fit makes exactly this many
        row = layout.row()
        row.active = mode in {'SPHERICITY', 'TOLERANCE', 'COUNT'}
        row.prop(self, "remove_redundant")

    def mode_value(self, mode):
        """The value the options give for ``mode``."""
        if mode == 'SPHERICITY':
            return float(self.sphericity)
        if mode == 'TOLERANCE':
            return float(self.tolerance)
        return float(self.count)

    def reduce(self, uos, mode, centers, radii, mesh=None, progress=None):
        """Work generator (:mod:`.jobs`): the ``uos`` call for ``mode`` on world-space spheres.

        :param mesh: (vertices, triangles) of the source mesh in world space, for the fit modes.
        :returns: a :class:`Reduction`.
        :raises ReductionError: a fit without a mesh, or a ``uos`` build without the function.
        :raises uos.UosError, uos.Cancelled: from ``uos``.
        """
        needed = "fit_spheres" if mode in FIT_MODES else "simplify"
        if not hasattr(uos, needed):
            raise ReductionError(f"the loaded uos module has no {needed}; rebuild it")
        # The options are read here, on the main thread; the work gets plain values.
        value = self.mode_value(mode)
        if mode in FIT_MODES:
            if mesh is None:
                raise ReductionError("Fit needs the source mesh")
            vertices, triangles = mesh
            count, conservative = int(self.count), mode == 'FIT_CONSERVATIVE'
            result = yield lambda: uos.fit_spheres(centers, radii, vertices, triangles, count,
                                                   conservative=conservative, progress=progress)
        else:
            keyword = {'SPHERICITY': "sphericity", 'TOLERANCE': "tolerance", 'COUNT': "count"}[mode]
            asked = int(self.count) if mode == 'COUNT' else value
            remove = bool(self.remove_redundant)
            result = yield lambda: uos.simplify(centers, radii, **{keyword: asked},
                                                remove_redundant=remove, progress=progress)
        cover = {}
        if mode in FIT_MODES:
            extent = np.ptp(np.asarray(mesh[0], dtype=np.float64).reshape(-1, 3), axis=0)
            cover = dict(worst_gap=float(getattr(result, "worst_gap", math.nan)),
                         worst_protrusion=float(getattr(result, "worst_protrusion", math.nan)),
                         cover_certified=bool(getattr(result, "cover_certified", False)),
                         diagonal=float(np.linalg.norm(extent)))
        return Reduction(
            mode=mode, value=value,
            centers=result.centers, radii=result.radii, input_count=len(radii),
            sigma=float(result.sigma), error_bound=float(result.error_bound),
            redundant_removed=int(result.redundant_removed),
            hausdorff=float(result.hausdorff), mean_distance=float(result.mean_distance),
            **cover,
        )


def describe(reduction):
    """One line about a reduction for the Info report."""
    text = f"{reduction.input_count} -> {len(reduction.radii)} spheres ({reduction.mode.lower()}"
    if reduction.mode not in FIT_MODES:
        text += f", sphericity {reduction.sigma:.3g}"
        if reduction.redundant_removed:
            text += f", {reduction.redundant_removed} redundant removed"
    if math.isfinite(reduction.error_bound):
        text += f", error bound {reduction.error_bound:.4g}"
    if math.isfinite(reduction.hausdorff):
        text += f", Hausdorff {reduction.hausdorff:.4g}, mean distance {reduction.mean_distance:.4g}"
    return text + ")"
