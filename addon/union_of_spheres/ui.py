# SPDX-License-Identifier: GPL-3.0-or-later
"""User interface: an Object menu entry (found by F3 menu search) and a sidebar panel."""

import bpy

from . import mesh_data, native
from .operators import OBJECT_OT_uos_convert


def has_sphere_info(obj):
    """True for an object made by the Convert operator, or any mesh with a ``radius`` attribute."""
    if obj is None or obj.type != 'MESH':
        return False
    return "uos_sphere_count" in obj or mesh_data.radius_attribute(obj.data) is not None


def draw_object_menu(self, context):
    """Entry in View3D > Object."""
    layout = self.layout
    layout.separator()
    layout.operator(OBJECT_OT_uos_convert.bl_idname, icon='MESH_UVSPHERE')


class VIEW3D_PT_uos(bpy.types.Panel):
    """Sidebar panel: the Convert button and facts about the active sphere set."""

    bl_idname = "VIEW3D_PT_uos"
    bl_label = "Union of Spheres"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Union of Spheres"

    def draw(self, context):
        layout = self.layout
        layout.operator(OBJECT_OT_uos_convert.bl_idname, icon='MESH_UVSPHERE')
        if not native.available():
            box = layout.box()
            box.alert = True
            box.label(text="Native module uos not found", icon='ERROR')
            box.label(text="Build it: cmake --build build")

        obj = context.active_object
        if not has_sphere_info(obj):
            return
        box = layout.box()
        box.label(text=obj.name, icon='OUTLINER_OB_POINTCLOUD')
        column = box.column(align=True)
        column.label(text=f"Spheres: {len(obj.data.vertices)}")
        if "uos_boundary_points" in obj:
            column.label(text=f"Boundary points: {obj['uos_boundary_points']}")
        if "uos_voxel_size" in obj:
            voxel = float(obj["uos_voxel_size"])
            column.label(text=f"Voxel size: {voxel:.4g}" if voxel > 0 else "Voxel size: none (vertices)")
        source = obj.get("uos_source")
        if isinstance(source, bpy.types.ID):
            column.label(text=f"Source: {source.name}")
        elif "uos_source" in obj:
            column.label(text="Source: (deleted)")
        if obj.mode == 'EDIT':
            column.label(text="Radius range: (leave Edit Mode)")
            return
        radii = mesh_data.read_radii(obj.data)
        if radii is not None and len(radii):
            column.label(text=f"Radius: {radii.min():.4g} – {radii.max():.4g}")


CLASSES = (VIEW3D_PT_uos,)


def register_menus():
    """Add the Object menu entry."""
    bpy.types.VIEW3D_MT_object.append(draw_object_menu)


def unregister_menus():
    """Remove the Object menu entry."""
    bpy.types.VIEW3D_MT_object.remove(draw_object_menu)
