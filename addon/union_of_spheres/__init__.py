# SPDX-License-Identifier: GPL-3.0-or-later
"""Union of Spheres: turn meshes and volumes into sets of spheres.

The geometry (boundary points, Delaunay spheres, inside/outside classification
after V. Ranjan's 1996 thesis) is done by the native ``uos`` module; this
add-on only moves data between Blender and ``uos`` and shows the result.

Files, one concept each:

* ``native.py``        finds and imports ``uos`` (never at register time)
* ``mesh_data.py``     bpy <-> numpy: evaluated world-space meshes, sphere-set objects
* ``display_nodes.py`` the "UoS Spheres" Geometry Nodes group, its material and
                       the radius display filter (``Object.uos_display``)
* ``reduce.py``        simplify / fit options and the ``uos`` calls behind them
* ``stats.py``         measurements cached on sphere-set objects for the panel
* ``jobs.py``          the native work under one progress bar, before any scene change
* ``sphere_sets.py``   sphere-set objects: which they are, world-space spheres, target collection
* ``convert.py``       conversion of objects without the operator (options, routes, sources)
* ``operators.py``     the Convert operator
* ``simplify.py``      the Simplify and Measure operators
* ``surface.py``       the Mesh from Sphere Set operator (union or blobby surface)
* ``metaballs.py``     the Sphere Set to Metaballs operator (blobby display, morphs too)
* ``selection_order.py`` the order objects were selected in (a depsgraph handler)
* ``match_sources.py`` world-space sphere sets of objects and the options for matching
* ``morph_object.py``  the morph object: key/path attributes, the "UoS Morph" node
                       group and the keyframed Factor
* ``morph.py``         the Morph Between Objects operator
* ``matching.py``      the Shape Distance and Register to Active operators
* ``export_spheres.py`` File > Export > Sphere Sets (URDF, cuRobo YAML, MJCF, JSON)
* ``ui.py``            Object menu entries and sidebar panel

Registration of everything happens here, in one place.
"""

bl_info = {
    "name": "Union of Spheres",
    "author": "Union of Spheres project",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Object > Convert / Simplify Union of Spheres, Mesh from Sphere Set, "
                "Sphere Set to Metaballs, "
                "Morph Between Objects, Shape Distance, Register to Active; Sidebar > Union of Spheres; "
                "File > Export > Sphere Sets",
    "description": "Convert meshes and OpenVDB volumes into unions of spheres (Ranjan 1996)",
    "support": "COMMUNITY",
    "category": "Object",
}

if "bpy" in locals():
    # Script reload (F3 "Reload Scripts"): reload the submodules too.
    import importlib

    for _module in (compat, native, mesh_data, sphere_sets, display_nodes, morph_object, reduce, stats,  # noqa: F821
                    jobs, convert, operators, simplify, surface, metaballs, selection_order, match_sources, morph,
                    matching, export_spheres, ui):
        importlib.reload(_module)
    del _module

import bpy

from . import (compat, native, mesh_data, sphere_sets, display_nodes, morph_object, reduce, stats, jobs,
               convert, operators, simplify, surface, metaballs, selection_order, match_sources, morph, matching,
               export_spheres, ui)

_CLASSES = (
    *display_nodes.CLASSES,
    *operators.CLASSES,
    *simplify.CLASSES,
    *surface.CLASSES,
    *metaballs.CLASSES,
    *morph.CLASSES,
    *matching.CLASSES,
    *export_spheres.CLASSES,
    *ui.CLASSES,
)


def register():
    """Register the operators, the panels, the menu entries (Object menu, File > Export),
    ``Object.uos_display`` and the
    selection-order handler (does not import ``uos``)."""
    for cls in _CLASSES:
        bpy.utils.register_class(cls)
    display_nodes.register_properties()
    selection_order.register_handlers()
    ui.register_menus()


def unregister():
    """Undo :func:`register` in reverse order."""
    ui.unregister_menus()
    selection_order.unregister_handlers()
    display_nodes.unregister_properties()
    for cls in reversed(_CLASSES):
        bpy.utils.unregister_class(cls)
