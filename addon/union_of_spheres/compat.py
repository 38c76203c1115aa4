"""Every difference between the Blender versions the add-on supports (3.4 LTS, 4.x, 5.x), in
one place: the rest of the add-on calls these and never reads ``bpy.app.version``.

Tested on Debian's Blender 3.4.1 and the ``bpy`` wheels 4.5 LTS and 5.0 (``scripts/test.sh``).
"""

import bpy

# Node-group interface (``NodeTree.interface``), ``is_modifier``, ``UILayout.progress``: 4.0.
NODE_TREE_INTERFACE = bpy.app.version >= (4, 0, 0)
LAYOUT_PROGRESS = bpy.app.version >= (4, 0, 0)
HAS_POINT_CLOUDS = (hasattr(bpy.types, "PointCloud")
                    and "pointclouds" in bpy.types.BlendData.bl_rna.properties.keys())
HAS_POINTS_TO_VOLUME = hasattr(bpy.types, "GeometryNodePointsToVolume")
# Materials and worlds always use nodes from 5.0 on (``use_nodes`` is deprecated there).
ALWAYS_NODES = bpy.app.version >= (5, 0, 0)


def use_nodes(datablock):
    """Give a material or world a node tree (``use_nodes = True`` before 5.0)."""
    if not ALWAYS_NODES:
        datablock.use_nodes = True


def new_interface_socket(tree, name, in_out, socket_type):
    """Add a group input ('INPUT') or output ('OUTPUT') socket."""
    if NODE_TREE_INTERFACE:
        return tree.interface.new_socket(name=name, in_out=in_out, socket_type=socket_type)
    sockets = tree.inputs if in_out == 'INPUT' else tree.outputs
    return sockets.new(socket_type, name)


def interface_sockets(tree, in_out):
    """[(name, socket type idname, socket)] of the group's inputs or outputs, in order."""
    if NODE_TREE_INTERFACE:
        return [(item.name, item.socket_type, item) for item in tree.interface.items_tree
                if item.item_type == 'SOCKET' and item.in_out == in_out]
    sockets = tree.inputs if in_out == 'INPUT' else tree.outputs
    return [(socket.name, socket.bl_socket_idname, socket) for socket in sockets]


def mark_as_modifier(tree):
    """Let the group be picked in a Geometry Nodes modifier (a flag from 4.0 on)."""
    if hasattr(tree, "is_modifier"):
        tree.is_modifier = True


def points_to_volume_by_amount(node):
    """Size the voxels of a Points to Volume node by its Voxel Amount input: a node property
    up to 4.x, a menu input socket ("Resolution Mode") from 5.0 on."""
    if hasattr(node, "resolution_mode"):
        node.resolution_mode = 'VOXEL_AMOUNT'
        return
    for socket in node.inputs:
        if socket.name == "Resolution Mode":
            socket.default_value = "Amount"
            return
    raise RuntimeError("Points to Volume has no resolution mode in this Blender version")


def action_fcurves(obj):
    """The F-curves of the action of ``obj``: ``Action.fcurves`` before 5.0 (4.4 and 4.5 map
    it to the first slot), the channel bag of its slot from 5.0 on (layered actions)."""
    animation = obj.animation_data
    if animation is None or animation.action is None:
        return []
    action = animation.action
    if hasattr(action, "fcurves"):
        return action.fcurves
    from bpy_extras import anim_utils
    channelbag = anim_utils.action_get_channelbag_for_slot(action, animation.action_slot)
    return channelbag.fcurves if channelbag is not None else []
