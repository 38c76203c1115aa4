# SPDX-License-Identifier: GPL-3.0-or-later
"""The Geometry Nodes group that shows a sphere set as spheres.

Input: a mesh whose vertices are sphere centres, with a float POINT attribute
``radius``.

* Render (Is Viewport false): Mesh to Points with Radius = the ``radius``
  attribute, so Cycles renders exact spheres (point cloud primitives).
* Viewport (Is Viewport true): Instance on Points of a low-resolution Ico
  Sphere scaled by ``radius`` (point clouds draw as dots in the viewport).

Both branches get the material "UoS Material" (Principled BSDF) through Set
Material, so renders are neither black nor pink. The group and the material
are created once per .blend and reused.

Blender API differences handled here:

* group interface: 3.x ``tree.inputs.new(type, name)`` / ``tree.outputs.new``;
  4.0+ ``tree.interface.new_socket(name, in_out=..., socket_type=...)``;
* Switch node: 3.x has one socket set per type, the unused ones unavailable
  (for geometry: ``Switch_001``, ``False_006``, ``True_006``, ``Output_006``);
  4.1+ has a single set whose type follows ``input_type``;
* Named Attribute: 3.x has one output per type, 4.x one output;
* 4.0+ node groups need ``is_modifier`` to be offered in the modifier menu.

Node sockets are therefore looked up by name, socket type and availability
(``socket.is_unavailable``), which is right on all versions.
"""

import bpy

from .mesh_data import RADIUS_ATTRIBUTE

GROUP_NAME = "UoS Spheres"
MATERIAL_NAME = "UoS Material"
MODIFIER_NAME = "UoS Display"
DETAIL_INPUT = "Viewport Detail"
DEFAULT_DETAIL = 1  # Ico Sphere subdivisions in the viewport: 20 triangles per sphere


def _new_interface_socket(tree, name, in_out, socket_type):
    """Add a group input ('INPUT') or output ('OUTPUT') socket on any version."""
    if bpy.app.version >= (4, 0, 0):
        return tree.interface.new_socket(name=name, in_out=in_out, socket_type=socket_type)
    sockets = tree.inputs if in_out == 'INPUT' else tree.outputs
    return sockets.new(socket_type, name)


def _socket(sockets, name, socket_type):
    """The available socket called ``name`` of type ``socket_type`` ('GEOMETRY', ...).

    Unavailable sockets (3.x keeps one hidden set per data type) are skipped.
    """
    for socket in sockets:
        if socket.name == name and socket.type == socket_type and not socket.is_unavailable:
            return socket
    raise KeyError(f"no {socket_type} socket '{name}' in {[s.name for s in sockets]}")


def ensure_material():
    """The material "UoS Material" (Principled BSDF), created if missing."""
    material = bpy.data.materials.get(MATERIAL_NAME)
    if material is not None:
        return material
    material = bpy.data.materials.new(MATERIAL_NAME)
    material.use_nodes = True
    color = (0.8, 0.35, 0.12, 1.0)
    material.diffuse_color = color  # viewport solid shading
    principled = next((n for n in material.node_tree.nodes if n.type == 'BSDF_PRINCIPLED'), None)
    if principled is None:
        principled = material.node_tree.nodes.new("ShaderNodeBsdfPrincipled")
        output = next(n for n in material.node_tree.nodes if n.type == 'OUTPUT_MATERIAL')
        material.node_tree.links.new(principled.outputs["BSDF"], output.inputs["Surface"])
    principled.inputs["Base Color"].default_value = color
    principled.inputs["Roughness"].default_value = 0.45
    return material


def _build(tree, material):
    """Fill an empty Geometry Nodes tree with the sphere display network."""
    nodes, links = tree.nodes, tree.links

    _new_interface_socket(tree, "Geometry", 'INPUT', "NodeSocketGeometry")
    detail = _new_interface_socket(tree, DETAIL_INPUT, 'INPUT', "NodeSocketInt")
    detail.default_value = DEFAULT_DETAIL
    detail.min_value = 1
    detail.max_value = 6
    detail.description = "Ico Sphere subdivisions of the spheres drawn in the viewport"
    _new_interface_socket(tree, "Geometry", 'OUTPUT', "NodeSocketGeometry")

    group_in = nodes.new("NodeGroupInput")
    group_in.location = (-800, 0)
    group_out = nodes.new("NodeGroupOutput")
    group_out.location = (600, 0)

    radius = nodes.new("GeometryNodeInputNamedAttribute")
    radius.data_type = 'FLOAT'
    radius.location = (-800, -250)
    _socket(radius.inputs, "Name", 'STRING').default_value = RADIUS_ATTRIBUTE
    radius_out = _socket(radius.outputs, "Attribute", 'VALUE')

    # Render branch: true spheres as a point cloud.
    to_points = nodes.new("GeometryNodeMeshToPoints")
    to_points.mode = 'VERTICES'
    to_points.location = (-400, 200)
    links.new(_socket(group_in.outputs, "Geometry", 'GEOMETRY'),
              _socket(to_points.inputs, "Mesh", 'GEOMETRY'))
    links.new(radius_out, _socket(to_points.inputs, "Radius", 'VALUE'))

    points_material = nodes.new("GeometryNodeSetMaterial")
    points_material.location = (-150, 200)
    links.new(_socket(to_points.outputs, "Points", 'GEOMETRY'),
              _socket(points_material.inputs, "Geometry", 'GEOMETRY'))
    _socket(points_material.inputs, "Material", 'MATERIAL').default_value = material

    # Viewport branch: low-resolution ico spheres scaled by the radius.
    ico = nodes.new("GeometryNodeMeshIcoSphere")
    ico.location = (-600, -450)
    _socket(ico.inputs, "Radius", 'VALUE').default_value = 1.0
    links.new(_socket(group_in.outputs, DETAIL_INPUT, 'INT'),
              _socket(ico.inputs, "Subdivisions", 'INT'))

    ico_material = nodes.new("GeometryNodeSetMaterial")
    ico_material.location = (-400, -450)
    links.new(_socket(ico.outputs, "Mesh", 'GEOMETRY'),
              _socket(ico_material.inputs, "Geometry", 'GEOMETRY'))
    _socket(ico_material.inputs, "Material", 'MATERIAL').default_value = material

    instances = nodes.new("GeometryNodeInstanceOnPoints")
    instances.location = (-150, -200)
    links.new(_socket(group_in.outputs, "Geometry", 'GEOMETRY'),
              _socket(instances.inputs, "Points", 'GEOMETRY'))
    links.new(_socket(ico_material.outputs, "Geometry", 'GEOMETRY'),
              _socket(instances.inputs, "Instance", 'GEOMETRY'))
    links.new(radius_out, _socket(instances.inputs, "Scale", 'VECTOR'))

    is_viewport = nodes.new("GeometryNodeIsViewport")
    is_viewport.location = (100, 250)

    switch = nodes.new("GeometryNodeSwitch")
    switch.input_type = 'GEOMETRY'
    switch.location = (350, 0)
    # 3.x: the geometry Switch uses the non-field boolean "Switch_001".
    links.new(_socket(is_viewport.outputs, "Is Viewport", 'BOOLEAN'),
              _socket(switch.inputs, "Switch", 'BOOLEAN'))
    links.new(_socket(points_material.outputs, "Geometry", 'GEOMETRY'),
              _socket(switch.inputs, "False", 'GEOMETRY'))
    links.new(_socket(instances.outputs, "Instances", 'GEOMETRY'),
              _socket(switch.inputs, "True", 'GEOMETRY'))
    links.new(_socket(switch.outputs, "Output", 'GEOMETRY'),
              _socket(group_out.inputs, "Geometry", 'GEOMETRY'))


def ensure_node_group():
    """The Geometry Nodes group "UoS Spheres", created once and then reused."""
    tree = bpy.data.node_groups.get(GROUP_NAME)
    if tree is not None and tree.bl_idname == "GeometryNodeTree":
        return tree
    tree = bpy.data.node_groups.new(GROUP_NAME, "GeometryNodeTree")
    try:
        _build(tree, ensure_material())
    except Exception:
        bpy.data.node_groups.remove(tree)
        raise
    if hasattr(tree, "is_modifier"):  # 4.0+
        tree.is_modifier = True
    return tree


def add_display_modifier(obj):
    """Give ``obj`` the Geometry Nodes modifier "UoS Display" using "UoS Spheres"."""
    modifier = obj.modifiers.new(MODIFIER_NAME, 'NODES')
    modifier.node_group = ensure_node_group()
    return modifier
