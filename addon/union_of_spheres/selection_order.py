# SPDX-License-Identifier: GPL-3.0-or-later
"""The order in which objects were selected (Blender does not keep it).

A ``depsgraph_update_post`` handler watches every update that touches the scene
(selecting and deselecting tag the scene) and keeps, per scene and view layer, the
names of the selected objects in the order they became selected: objects selected
in the same update are appended by name. The record lives in this module only (it
is not saved in the .blend) and is cleared when a file is loaded.

The handler also fires in background mode (``blender -b``): after ``select_set``, the
next ``view_layer.update()`` or ``context.evaluated_depsgraph_get()`` runs it. When it
has not seen an object being selected (a renamed object, a selection made before the
add-on was enabled, or no depsgraph update in between), that object's order is
unknown: :func:`ordered_selection` puts such objects first, by name.
"""

import bpy
from bpy.app.handlers import persistent

# (scene name, view layer name) -> names of the selected objects, first selected first.
_orders = {}


def _key(scene, view_layer):
    return scene.name, view_layer.name


def record(scene, view_layer):
    """Bring the record of ``view_layer`` up to date with its current selection."""
    key = _key(scene, view_layer)
    selected = {obj.name for obj in view_layer.objects.selected}
    kept = [name for name in _orders.get(key, ()) if name in selected]
    _orders[key] = kept + sorted(selected.difference(kept))


def recorded(scene, view_layer):
    """The recorded names of ``view_layer``, first selected first (a copy)."""
    return list(_orders.get(_key(scene, view_layer), ()))


def ordered_selection(context):
    """The selected objects of the context's view layer in selection order.

    Objects whose order is unknown come first, by name; then the recorded ones, first
    selected first; the active object, when selected, is always last.
    """
    selected = list(context.selected_objects)
    names = {obj.name for obj in selected}
    tracked = [name for name in recorded(context.scene, context.view_layer) if name in names]
    rank = {name: index for index, name in enumerate(tracked)}
    unknown = sorted((obj for obj in selected if obj.name not in rank), key=lambda obj: obj.name)
    ordered = unknown + sorted((obj for obj in selected if obj.name in rank),
                               key=lambda obj: rank[obj.name])
    active = context.active_object
    if active is not None and active in ordered:
        ordered.remove(active)
        ordered.append(active)
    return ordered


def objects_from_names(text):
    """The objects named in ``text`` (names separated by ';', blanks around them ignored).

    :raises KeyError: naming the first object that does not exist.
    """
    objects = []
    for name in (part.strip() for part in text.split(";")):
        if not name:
            continue
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise KeyError(name)
        objects.append(obj)
    return objects


@persistent
def _on_depsgraph_update(scene, depsgraph):
    if depsgraph.id_type_updated('SCENE'):
        record(scene, depsgraph.view_layer)


@persistent
def _on_load(*_args):
    _orders.clear()


def register_handlers():
    """Start recording (idempotent)."""
    if _on_depsgraph_update not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(_on_depsgraph_update)
    if _on_load not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(_on_load)


def unregister_handlers():
    """Stop recording and forget the record."""
    if _on_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(_on_depsgraph_update)
    if _on_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(_on_load)
    _orders.clear()
