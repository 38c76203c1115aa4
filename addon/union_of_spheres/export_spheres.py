# SPDX-License-Identifier: GPL-3.0-or-later
"""File > Export > Sphere Sets: the selected sphere-set objects as one kinematic tree, written
by ``uos.write_link_spheres`` as a URDF (collision spheres), cuRobo's sphere YAML, a MuJoCo
MJCF or a JSON file.

Every selected sphere-set object is one link named after the object. Its spheres are written
in the object's own frame, its uniform scale baked into centres and radii, so the link origin
is the object's world matrix without the scale; a link's parent is its nearest ancestor that
is exported too (its origin then relative to that ancestor), else it is a root. The file is
written only when every object could be read. The writing (and every check of the tree) is
the library's.
"""

import math
import os

import bpy
import numpy as np
from bpy.props import EnumProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from . import mesh_data, native
from .sphere_sets import is_sphere_set

# Format items, with the extension the file browser gives each (the library picks the writer
# by the extension, so a path typed with another known extension gets that format).
FORMATS = (
    ('URDF', "URDF", "A robot description with one <collision> sphere per sphere (.urdf)", ".urdf"),
    ('CUROBO', "cuRobo YAML", "cuRobo's collision_spheres file: link name to centres and radii (.yml)", ".yml"),
    ('MJCF', "MuJoCo MJCF", "A MuJoCo model: nested bodies with sphere geoms (.xml)", ".xml"),
    ('JSON', "JSON", "Every link with its origin, parent, spheres and fit figures (.json)", ".json"),
)
EXTENSIONS = {item[0]: item[3] for item in FORMATS}
KNOWN_EXTENSIONS = (".urdf", ".yaml", ".yml", ".xml", ".mjcf", ".json")


class ExportError(Exception):
    """A problem with one selected object, reported to the user as is."""


def link_frame(obj):
    """(origin 4x4 without scale, uniform scale) of ``obj``'s world matrix.

    :raises ExportError: a zero, mirrored or non-uniform scale (spheres would not stay spheres).
    """
    matrix = mesh_data.matrix_to_numpy(obj.matrix_world)
    scale, uniform = mesh_data.radius_scale(matrix)
    if scale <= 0.0:
        raise ExportError(f"'{obj.name}' has zero scale")
    if not uniform:
        sx, sy, sz = (abs(v) for v in obj.matrix_world.to_scale())
        raise ExportError(f"'{obj.name}' is scaled non-uniformly ({sx:.4g}, {sy:.4g}, {sz:.4g}), so its "
                          "spheres are ellipsoids; give it a uniform scale (or apply the scale) first")
    if np.linalg.det(matrix[:3, :3]) < 0.0:
        raise ExportError(f"'{obj.name}' is mirrored (a negative scale); a link frame cannot be")
    origin = matrix.copy()
    origin[:3, :3] /= scale
    return origin, scale


def _figure(obj, key, scale):
    value = obj.get(key)
    return float(value) * scale if value is not None and math.isfinite(float(value)) else None


def link_of(obj, parent, frames):
    """The ``uos.write_link_spheres`` dict of ``obj``.

    :param parent: the exported object it hangs from, or None for a root.
    :param frames: object name -> (world origin without scale, scale) of every exported object.
    :raises ExportError: Edit Mode, no ``radius`` attribute, or counts that differ.
    """
    if obj.mode == 'EDIT':
        raise ExportError(f"'{obj.name}' is in Edit Mode; leave Edit Mode first")
    radii = mesh_data.read_radii(obj.data)
    if radii is None:
        raise ExportError(f"'{obj.name}' has no float point attribute 'radius'")
    centers = mesh_data.read_vertices(obj.data)
    if len(centers) != len(radii):
        raise ExportError(f"'{obj.name}' has {len(centers)} vertices but {len(radii)} radii")
    world, scale = frames[obj.name]
    link = {"name": obj.name, "centers": centers * scale, "radii": radii * scale}
    if parent is None:
        link["origin"] = world
    else:
        link["parent"] = parent.name
        link["origin"] = np.linalg.inv(frames[parent.name][0]) @ world
    for key in ("worst_gap", "worst_protrusion", "diagonal"):
        value = _figure(obj, f"uos_{key}", scale)
        if value is not None:
            link[key] = value
    return link


def exported_parent(obj, exported):
    """The nearest ancestor of ``obj`` among ``exported`` (names), or None."""
    parent = obj.parent
    while parent is not None and parent.name not in exported:
        parent = parent.parent
    return parent


def tree_links(objects, active=None):
    """The link dicts of ``objects``, parents before children: the roots with ``active``
    first (the URDF's root), then by name; each one's children by name.

    :raises ExportError: from :func:`link_frame` or :func:`link_of`.
    """
    exported = {obj.name for obj in objects}
    frames = {obj.name: link_frame(obj) for obj in objects}
    parents = {obj.name: exported_parent(obj, exported) for obj in objects}
    children = {}
    for obj in objects:
        key = parents[obj.name].name if parents[obj.name] is not None else None
        children.setdefault(key, []).append(obj)
    roots = sorted(children.get(None, []), key=lambda o: (o != active, o.name))
    links, stack = [], list(reversed(roots))
    while stack:
        obj = stack.pop()
        links.append(link_of(obj, parents[obj.name], frames))
        stack.extend(sorted(children.get(obj.name, []), key=lambda o: o.name, reverse=True))
    return links


class UOS_OT_export_sphere_sets(bpy.types.Operator, ExportHelper):
    """Write the selected sphere sets as the collision spheres of one robot or model"""

    bl_idname = "export_scene.uos_sphere_sets"
    bl_label = "Export Sphere Sets"
    bl_description = (
        "Write the selected sphere-set objects as the links of one tree (parents from the object "
        "hierarchy): URDF collision spheres, cuRobo's sphere YAML, a MuJoCo MJCF or JSON"
    )
    bl_options = {'REGISTER'}

    filename_ext: StringProperty(default=".urdf", options={'HIDDEN'})  # ExportHelper: follows Format
    filter_glob: StringProperty(default="*.urdf;*.yaml;*.yml;*.xml;*.mjcf;*.json", options={'HIDDEN'})
    file_format: EnumProperty(
        name="Format",
        description="The file to write; a path typed with another known extension (.urdf, "
                    ".yaml/.yml, .xml/.mjcf, .json) is written in that extension's format",
        items=tuple(item[:3] for item in FORMATS),
        default='URDF',
    )
    robot_name: StringProperty(
        name="Name",
        description="The URDF robot's or MJCF model's name (empty: the file's name)",
        default="",
    )
    source_urdf: StringProperty(
        name="Source URDF",
        description="URDF only: a robot description whose links are named like the objects; its "
                    "visuals, joints and everything else are kept and the objects' links get "
                    "their spheres as collisions (empty: a new URDF from the object hierarchy)",
        default="",
        subtype='FILE_PATH',
    )

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT'

    def check(self, context):
        self.filename_ext = EXTENSIONS[self.file_format]
        return ExportHelper.check(self, context)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(self, "file_format")
        layout.prop(self, "robot_name")
        row = layout.row()
        row.active = self.file_format == 'URDF'
        row.prop(self, "source_urdf")

    def _path(self):
        path = bpy.path.abspath(self.filepath)
        if os.path.splitext(path)[1].lower() not in KNOWN_EXTENSIONS:
            path = bpy.path.ensure_ext(path, EXTENSIONS[self.file_format])
        return path

    def execute(self, context):
        objects = [obj for obj in context.selected_objects if is_sphere_set(obj)]
        if not objects:
            self.report({'ERROR'}, "Select at least one sphere-set object to export (the objects the "
                                   "Convert operator makes); nothing was written")
            return {'CANCELLED'}
        for obj in context.selected_objects:
            if not is_sphere_set(obj):
                self.report({'WARNING'}, f"Skipped '{obj.name}': it is not a sphere set")
        uos = native.load_or_report(self)
        if uos is None:
            return {'CANCELLED'}
        if not hasattr(uos, "write_link_spheres"):
            self.report({'ERROR'}, "the loaded uos module has no write_link_spheres; rebuild it")
            return {'CANCELLED'}
        path = self._path()
        source = ""
        if self.source_urdf and os.path.splitext(path)[1].lower() == ".urdf":
            urdf = bpy.path.abspath(self.source_urdf)
            try:
                with open(urdf, encoding="utf-8") as file:
                    source = file.read()
            except OSError as ex:
                self.report({'ERROR'}, f"Cannot read the source URDF {urdf}: {ex.strerror}")
                return {'CANCELLED'}
        try:
            links = tree_links(objects, context.view_layer.objects.active)
        except ExportError as ex:
            self.report({'ERROR'}, f"Cannot export: {ex}; nothing was written")
            return {'CANCELLED'}
        name = self.robot_name or os.path.splitext(os.path.basename(path))[0] or "spheres"
        try:
            uos.write_link_spheres(path, links, name=name, source_urdf=source)
        except uos.UosError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        count = sum(len(link["radii"]) for link in links)
        self.report({'INFO'}, f"Wrote {len(links)} sphere sets ({count} spheres) to {path}")
        return {'FINISHED'}


def draw_export_menu(self, context):
    """The entry in File > Export."""
    self.layout.operator(UOS_OT_export_sphere_sets.bl_idname, text="Sphere Sets (URDF / cuRobo YAML / MJCF / JSON)")


CLASSES = (UOS_OT_export_sphere_sets,)
