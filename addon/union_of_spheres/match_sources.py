# SPDX-License-Identifier: GPL-3.0-or-later
"""World-space sphere sets of objects, and the options, for the matching operators.

Morph Between Objects, Shape Distance and Register to Active all match sphere sets
(thesis ch. 6). Each object gives one, in WORLD space, without any scene change:

* a sphere set made by Convert or Simplify (``uos_sphere_count``): its spheres, taken to
  world space (it must be scaled uniformly);
* a mesh (evaluated, with modifiers) or a volume (its .vdb file): converted as Convert
  does, at the operator's Resolution (:mod:`.operators`).

A set with more spheres than the Sphere Budget is simplified to about that many
(``uos.simplify`` in Count mode, within 1%); smaller sets are used as they are.
"""

from dataclasses import dataclass, field
from typing import List

import re

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from . import jobs, morph_object, native
from .convert import ConversionError, ConvertOptions, convert_mesh_object, convert_volume_object
from .sphere_sets import SphereSetError, is_sphere_set, world_spheres

SOURCE_TYPES = {'MESH', 'VOLUME'}
DEFAULT_BUDGET = 500
DEFAULT_RESOLUTION = 64


class SourceError(Exception):
    """An object that cannot give a sphere set, reported to the user as is."""


# What compute_all reports as a failure of one object (besides uos errors).
ERRORS = (SourceError, ConversionError)


@dataclass
class SphereModel:
    """One object's sphere set, in world space."""

    obj: bpy.types.Object
    centers: object  # (N, 3) float64
    radii: object  # (N,) float64
    converted: bool  # False: the spheres of a sphere-set object
    input_count: int  # spheres before simplifying to the budget
    warnings: List[str] = field(default_factory=list)

    def arrays(self):
        """(centers, radii), the ``SphereModel`` tuple of the ``uos`` matching functions."""
        return self.centers, self.radii


def check_source(obj):
    """Cheap checks before any work.

    :raises SourceError: not a mesh, volume or sphere set; a morph object; Edit Mode.
    """
    if obj.type not in SOURCE_TYPES:
        raise SourceError(f"it is a {obj.type.lower()}, not a mesh, volume or sphere set")
    if morph_object.is_morph_object(obj):
        raise SourceError("it is a morph object; use the objects it morphs between instead")
    if obj.mode == 'EDIT':
        raise SourceError("it is in Edit Mode; leave Edit Mode first")


def sphere_model(uos, obj, depsgraph, budget, resolution, progress):
    """Work generator (:mod:`.jobs`): the world-space sphere set of ``obj`` within ``budget`` spheres (no scene changes).

    :raises SourceError, ConversionError: a bad object; ``uos.UosError``, ``uos.Cancelled``.
    """
    warnings = []
    if is_sphere_set(obj):
        try:
            centers, radii, _matrix, _scale = world_spheres(obj)
        except SphereSetError as ex:
            raise SourceError(str(ex)) from ex
    else:
        convert = convert_mesh_object if obj.type == 'MESH' else convert_volume_object
        # The conversion, then (when over budget) the simplification: its share of the bar.
        converted = yield from convert(uos, obj, depsgraph, ConvertOptions(resolution=resolution),
                                       progress.part(0.0, 0.7))
        centers, radii, result = converted.centers, converted.radii, converted.result
        warnings = converted.warnings
        warnings.extend(f"{obj.name}: {w}" for w in result.warnings)
        if len(radii) == 0:
            raise SourceError("no spheres were made (is the object empty?)")
    count = len(radii)
    if count > budget:
        simplified = yield lambda: uos.simplify(centers, radii, count=int(budget), progress=progress.part(0.7, 1.0))
        centers, radii = simplified.centers, simplified.radii
    return SphereModel(obj=obj, centers=np.asarray(centers, dtype=np.float64),
                       radii=np.asarray(radii, dtype=np.float64), converted=not is_sphere_set(obj),
                       input_count=count, warnings=warnings)


def sphere_models(operator, context, objects, verb):
    """Work generator (:mod:`.jobs`): (uos, [SphereModel per object]) under one progress bar, or None after one error.

    Every object is checked first (an error names it: "Cannot {verb} 'name': ..."); an
    object listed twice is computed once. Warnings are reported.
    """
    for obj in objects:
        try:
            check_source(obj)
        except SourceError as ex:
            operator.report({'ERROR'}, f"Cannot {verb} '{obj.name}': {ex}")
            return None
    uos = native.load_or_report(operator)
    if uos is None:
        return None
    depsgraph = context.evaluated_depsgraph_get()
    unique = list(dict.fromkeys(objects))
    budget, resolution = operator.sphere_budget, operator.resolution
    models = yield from jobs.compute_all(
        operator, context.window_manager, uos, unique,
        lambda obj, progress: sphere_model(uos, obj, depsgraph, budget, resolution, progress),
        cancelled="Cancelled while preparing the spheres of '{}'; nothing was changed",
        failed=f"Cannot {verb} '{{}}'", errors=ERRORS)
    if models is None:
        return None
    for model in models:
        for warning in model.warnings:
            operator.report({'WARNING'}, warning)
    by_object = dict(zip(unique, models))
    return uos, [by_object[obj] for obj in objects]


ALIGNMENT_ITEMS = (
    ('MOMENTS', "Moments",
     "Before matching, align the models by their solids: centres of mass, principal axes of "
     "inertia and enclosing diameters (thesis 6.3.1)"),
    ('KEEP', "Keep Transforms",
     "Keep the objects' orientation: align only the centres of mass and enclosing diameters"),
)


def size_weight_property(default):
    """The ``weight_size`` property (operators that match by other defaults redefine it)."""
    return FloatProperty(
        name="Size Weight",
        description="ws: weight of the squared difference of matched radii",
        default=default, min=0.0, max=1.0,
    )


def feature_weight_property(default):
    """The ``weight_feature`` property (operators that match by other defaults redefine it)."""
    return FloatProperty(
        name="Feature Weight",
        description="wf: weight of the feature distance (directions and radius gradients "
                    "towards each sphere's largest neighbours)",
        default=default, min=0.0, max=1.0,
    )


def with_object_names(call, objects, uos):
    """Work generator (:mod:`.jobs`): ``call()`` as one piece of work; a ``uos`` error that
    speaks of "model k" names the k-th object instead."""
    names = [obj.name for obj in objects]
    try:
        return (yield call)
    except uos.UosError as ex:
        def name(match):
            k = int(match.group(1))
            return f"'{names[k]}'" if k < len(names) else match.group(0)
        raise type(ex)(re.sub(r"\bmodel (\d+)", name, str(ex))) from None


class MatchProperties:
    """Operator properties shared by the matching operators (mixed into operators)."""

    weight_position: FloatProperty(
        name="Position Weight",
        description="wp: weight of the squared distance between matched sphere centres "
                    "(in the normalised frame, thesis 6.3.3)",
        default=1.0, min=0.0, max=1.0,
    )
    weight_size: size_weight_property(1.0)
    weight_feature: feature_weight_property(1.0)
    alignment: EnumProperty(
        name="Alignment",
        description="How the models are put on top of each other before matching",
        items=ALIGNMENT_ITEMS,
        default='MOMENTS',
    )
    segmentation: BoolProperty(
        name="Segmentation",
        description="Match spheres only within matching parts (parts from the skeleton of the "
                    "regular triangulation, thesis 6.3.2), e.g. finger to finger",
        default=False,
    )
    sphere_budget: IntProperty(
        name="Sphere Budget",
        description="Sphere sets and conversions of meshes and volumes with more spheres than "
                    "this are simplified to about this many before matching; smaller ones are "
                    "used as they are (at most 8000: matching cost grows with the product of "
                    "the counts)",
        default=DEFAULT_BUDGET, min=8, soft_max=5000, max=8000,
    )
    resolution: IntProperty(
        name="Resolution",
        description="Meshes are converted with this many voxels along the longest side of "
                    "their bounding box (volumes: their .vdb file is read)",
        default=DEFAULT_RESOLUTION, min=8, max=1024,
    )

    def weights(self):
        """(wp, ws, wf)."""
        return float(self.weight_position), float(self.weight_size), float(self.weight_feature)

    def match_keywords(self):
        """The keyword arguments every ``uos`` matching function takes."""
        return {"weights": self.weights(), "alignment": self.alignment.lower(),
                "segmentation": bool(self.segmentation)}

    def check_weights(self):
        """An error message when the weights cannot be used, else None."""
        if not any(self.weights()):
            return "The position, size and feature weights cannot all be 0"
        return None

    def draw_matching(self, layout):
        """Draw the weights, alignment and segmentation."""
        column = layout.column(align=True)
        column.prop(self, "weight_position")
        column.prop(self, "weight_size")
        column.prop(self, "weight_feature")
        layout.prop(self, "alignment")
        layout.prop(self, "segmentation")

    def draw_sources(self, layout):
        """Draw the sphere budget and resolution."""
        column = layout.column(heading="Sources")
        column.prop(self, "sphere_budget")
        column.prop(self, "resolution")


def describe(model):
    """'name' (N spheres[, converted][, simplified from M]) for reports."""
    origin = ", converted" if model.converted else ""
    count = len(model.radii)
    simplified = f", simplified from {model.input_count}" if model.input_count != count else ""
    return f"'{model.obj.name}' ({count} spheres{origin}{simplified})"

