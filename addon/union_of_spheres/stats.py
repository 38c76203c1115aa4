# SPDX-License-Identifier: GPL-3.0-or-later
"""Facts about a sphere set, cached on its object as custom properties for the panel.

Measuring (``uos.measure_union``, ``uos.radius_histogram``) is done by the
operators, never in a panel's ``draw``. Everything is stored in OBJECT space
(the units of the mesh's vertices and ``radius`` attribute); the panel scales
it by the object's current uniform scale, so moving or scaling the object
keeps the shown values right. The custom properties:

* ``uos_measured_count``: sphere count when measured (the panel calls the
  numbers stale when the mesh has another count);
* ``uos_volume``, ``uos_area``, ``uos_centroid`` (3 floats),
  ``uos_measure_accuracy`` (the relative accuracy ``uos`` states);
* ``uos_histogram_edges`` (:data:`HISTOGRAM_BINS` + 1 floats) and
  ``uos_histogram_counts`` (:data:`HISTOGRAM_BINS` ints) of the radii;
* after a simplification or fit: ``uos_reduction`` (the mode),
  ``uos_reduction_value``, ``uos_reduced_from`` (the count before),
  ``uos_sigma``, ``uos_error_bound`` (inf when ``uos`` states none, as for fits),
  ``uos_error_bound_total`` (summed over repeated simplifications, Observation 3
  bounds add up), ``uos_redundant_removed``, and for fits ``uos_hausdorff``,
  ``uos_mean_distance``, ``uos_budget`` (the sphere count asked for), and when ``uos``
  states them ``uos_worst_gap``, ``uos_worst_protrusion``, ``uos_cover_certified`` and
  ``uos_diagonal`` (the source mesh's bounding-box diagonal, for the % figures).
"""

import math
from dataclasses import dataclass

import numpy as np

HISTOGRAM_BINS = 12

MEASURE_KEYS = ("uos_measured_count", "uos_volume", "uos_area", "uos_centroid", "uos_measure_accuracy",
                "uos_histogram_edges", "uos_histogram_counts")
REDUCTION_KEYS = ("uos_reduction", "uos_reduction_value", "uos_reduced_from", "uos_sigma",
                  "uos_error_bound", "uos_error_bound_total", "uos_redundant_removed",
                  "uos_hausdorff", "uos_mean_distance", "uos_budget", "uos_worst_gap",
                  "uos_worst_protrusion", "uos_cover_certified", "uos_diagonal")


class MeasureUnavailable(Exception):
    """The loaded ``uos`` has no ``measure_union`` (an older build)."""


@dataclass
class Measurements:
    """What :func:`measure` found, in object space."""

    count: int
    volume: float
    area: float
    centroid: tuple
    accuracy: float
    edges: list
    counts: list


def measure(uos, centers, radii, progress=None):
    """Measure a sphere set (object-space arrays) with ``uos``.

    :raises MeasureUnavailable: when ``uos`` is too old to measure unions.
    :raises uos.UosError, uos.Cancelled: from ``uos``.
    """
    if not hasattr(uos, "measure_union"):
        raise MeasureUnavailable("the loaded uos module has no measure_union; rebuild it")
    # Measure what the mesh stores: its vertices and radius attribute are float32.
    centers = np.asarray(centers, dtype=np.float32).astype(np.float64)
    radii = np.asarray(radii, dtype=np.float32).astype(np.float64)
    union = uos.measure_union(centers, radii, progress=progress)
    edges, counts = uos.radius_histogram(radii, HISTOGRAM_BINS)
    return Measurements(
        count=len(radii), volume=float(union.volume), area=float(union.area),
        centroid=tuple(float(v) for v in np.asarray(union.centroid).reshape(3)),
        accuracy=float(union.relative_accuracy),
        edges=[float(v) for v in edges], counts=[int(v) for v in counts],
    )


def store_measurements(obj, measurements):
    """Write :class:`Measurements` onto ``obj`` as custom properties."""
    obj["uos_measured_count"] = measurements.count
    obj["uos_volume"] = measurements.volume
    obj["uos_area"] = measurements.area
    obj["uos_centroid"] = list(measurements.centroid)
    obj["uos_measure_accuracy"] = measurements.accuracy
    obj["uos_histogram_edges"] = measurements.edges
    obj["uos_histogram_counts"] = measurements.counts


def clear_measurements(obj):
    """Remove stored measurements (they no longer describe the spheres)."""
    for key in MEASURE_KEYS:
        if key in obj:
            del obj[key]


def store_reduction(obj, reduction, scale, previous_total=0.0):
    """Write what a :class:`reduce.Reduction` (world units) guarantees onto ``obj`` (object units).

    :param scale: the object's uniform world scale (world length = scale * object length).
    :param previous_total: the object-space error bound the input already carried.
    """
    for key in REDUCTION_KEYS:
        if key in obj:
            del obj[key]
    obj["uos_reduction"] = reduction.mode
    obj["uos_reduction_value"] = reduction.value
    obj["uos_reduced_from"] = reduction.input_count
    obj["uos_sigma"] = reduction.sigma
    obj["uos_redundant_removed"] = reduction.redundant_removed
    bound = reduction.error_bound / scale
    obj["uos_error_bound"] = bound if math.isfinite(bound) else math.inf
    total = previous_total + bound
    obj["uos_error_bound_total"] = total if math.isfinite(total) else math.inf
    if math.isfinite(reduction.hausdorff):
        obj["uos_hausdorff"] = reduction.hausdorff / scale
        obj["uos_mean_distance"] = reduction.mean_distance / scale
    if reduction.mode in ('FIT', 'FIT_CONSERVATIVE'):
        obj["uos_budget"] = int(reduction.value)
        if math.isfinite(reduction.worst_gap) and math.isfinite(reduction.worst_protrusion):
            obj["uos_worst_gap"] = reduction.worst_gap / scale
            obj["uos_worst_protrusion"] = reduction.worst_protrusion / scale
            obj["uos_cover_certified"] = bool(reduction.cover_certified)
        if math.isfinite(reduction.diagonal):
            obj["uos_diagonal"] = reduction.diagonal / scale


def previous_error_total(obj):
    """The object-space error bound a sphere set already carries from earlier simplifications."""
    value = obj.get("uos_error_bound_total")
    return float(value) if value is not None else 0.0
