"""Convert the Stanford bunny into a union of spheres and render it with Cycles.

    blender -b --factory-startup --python examples/convert_bunny.py -- --out DIR

Enables the add-on straight from this repository (``addon/`` on ``sys.path``,
then Blender's ``addon_utils.enable``) and imports ``uos`` from
``$UOS_BUILD_DIR/python`` (default ``<repo>/build/python``). The bunny is
``data/meshes/bunny00.off`` from CGAL's data tarball (libcgal-dev); without the
tarball Blender's monkey is used instead. Writes ``DIR/bunny_uos.blend`` and
``DIR/bunny_uos.png`` and prints a summary.
"""

import argparse
import math
import os
import sys
import tarfile
import tempfile
import time

import bpy
from mathutils import Vector

sys.dont_write_bytecode = True  # keep __pycache__ out of the work tree

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ADDON = "union_of_spheres"
CGAL_DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"
BUNNY_MEMBER = "data/meshes/bunny00.off"


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="convert_bunny.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", required=True, help="folder for bunny_uos.blend and bunny_uos.png")
    parser.add_argument("--samples", type=int, default=32, help="Cycles samples (default 32)")
    parser.add_argument("--width", type=int, default=480)
    parser.add_argument("--height", type=int, default=360)
    return parser.parse_args(argv)


def enable_addon():
    """Put uos and the repo's add-on on sys.path and enable it as Blender does."""
    import addon_utils

    build_dir = os.path.abspath(os.environ.get("UOS_BUILD_DIR", os.path.join(REPO, "build")))
    for path in (os.path.join(build_dir, "python"), os.path.join(REPO, "addon")):
        if path not in sys.path:
            sys.path.insert(0, path)
    errors = []
    module = addon_utils.enable(ADDON, default_set=True, handle_error=errors.append)
    if module is None:
        sys.exit(f"convert_bunny: cannot enable the add-on {ADDON!r}: {errors}")
    return module


def clear_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)


def load_bunny(scene):
    """The bunny as a mesh object (the monkey when CGAL's data is missing)."""
    if os.path.isfile(CGAL_DATA):
        import uos

        mesh_data = sys.modules[ADDON + ".mesh_data"]
        with tempfile.TemporaryDirectory() as folder:
            with tarfile.open(CGAL_DATA) as archive:
                archive.extract(archive.getmember(BUNNY_MEMBER), path=folder)
            vertices, triangles = uos.read_mesh(os.path.join(folder, BUNNY_MEMBER))
        bunny = mesh_data.new_mesh_object("Bunny", vertices, triangles, scene.collection)
        bunny.rotation_euler = (math.radians(90.0), 0.0, 0.0)  # the bunny is Y-up
        print(f"convert_bunny: loaded {BUNNY_MEMBER}: {len(vertices)} vertices, {len(triangles)} triangles")
    else:
        print(f"convert_bunny: {CGAL_DATA} not found (install libcgal-dev); using Blender's monkey instead")
        bpy.ops.mesh.primitive_monkey_add(size=1.0)
        bunny = bpy.context.active_object
        bunny.name = "Bunny"
    bpy.context.view_layer.update()
    return bunny


def sphere_box(obj):
    """World bounding box of a sphere set: min / max of centre -+ radius."""
    mesh_data = sys.modules[ADDON + ".mesh_data"]
    centres = mesh_data.transform_points(obj.matrix_world, mesh_data.read_vertices(obj.data))
    radii = mesh_data.read_radii(obj.data)[:, None]
    return Vector((centres - radii).min(axis=0)), Vector((centres + radii).max(axis=0))


def stage(scene, target, args):
    """Camera, lights, ground, world and Cycles settings framing ``target``."""
    low, high = sphere_box(target)
    centre = (low + high) / 2
    size = (high - low).length

    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.data.lens = 50
    scene.collection.objects.link(camera)
    direction = Vector((1.0, -1.6, 0.75)).normalized()
    camera.location = centre + direction * size * 1.85
    camera.rotation_euler = (centre - camera.location).to_track_quat('-Z', 'Y').to_euler()
    scene.camera = camera

    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    sun.data.energy = 2.2
    sun.data.angle = math.radians(8)
    sun.rotation_euler = (math.radians(50), math.radians(10), math.radians(35))
    scene.collection.objects.link(sun)
    fill = bpy.data.objects.new("Fill", bpy.data.lights.new("Fill", 'AREA'))
    fill.data.energy = 25.0 * size * size
    fill.data.size = size
    fill.location = centre + Vector((-1.5, -1.0, 1.2)) * size
    fill.rotation_euler = (centre - fill.location).to_track_quat('-Z', 'Y').to_euler()
    scene.collection.objects.link(fill)

    bpy.ops.mesh.primitive_plane_add(size=size * 20, location=(centre.x, centre.y, low.z))
    ground = bpy.context.active_object
    ground.name = "Ground"
    material = bpy.data.materials.new("Ground")
    material.use_nodes = True
    principled = material.node_tree.nodes["Principled BSDF"]
    principled.inputs["Base Color"].default_value = (0.55, 0.55, 0.58, 1.0)
    principled.inputs["Roughness"].default_value = 0.8
    ground.data.materials.append(material)

    world = scene.world or bpy.data.worlds.new("World")
    scene.world = world
    world.use_nodes = True
    background = world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (0.62, 0.70, 0.80, 1.0)
    background.inputs["Strength"].default_value = 0.45

    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = args.samples
    scene.cycles.use_denoising = False
    scene.render.resolution_x = args.width
    scene.render.resolution_y = args.height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'


def main():
    args = parse_args()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    addon = enable_addon()
    print(f"convert_bunny: add-on from {addon.__file__}")

    scene = bpy.context.scene
    clear_scene()
    bunny = load_bunny(scene)
    for obj in scene.objects:
        obj.select_set(obj == bunny)
    bpy.context.view_layer.objects.active = bunny

    start = time.perf_counter()
    result = bpy.ops.object.uos_convert()  # default settings
    seconds = time.perf_counter() - start
    if result != {'FINISHED'}:
        sys.exit(f"convert_bunny: conversion failed: {result}")
    spheres = bpy.context.active_object
    bunny.hide_render = True
    bunny.hide_set(True)

    stage(scene, spheres, args)
    blend_path = os.path.join(out, "bunny_uos.blend")
    png_path = os.path.join(out, "bunny_uos.png")
    bpy.ops.wm.save_as_mainfile(filepath=blend_path)
    scene.render.filepath = png_path
    render_start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    render_seconds = time.perf_counter() - render_start

    print("convert_bunny: summary")
    print(f"  source:          {bunny.name} ({len(bunny.data.vertices)} vertices)")
    print(f"  spheres:         {spheres['uos_sphere_count']}")
    print(f"  boundary points: {spheres['uos_boundary_points']}")
    print(f"  voxel size:      {spheres['uos_voxel_size']:.5g}")
    print(f"  convert seconds: {seconds:.2f}")
    print(f"  render seconds:  {render_seconds:.2f}")
    print(f"  wrote {blend_path}")
    print(f"  wrote {png_path}")


if __name__ == "__main__":
    try:
        main()
    except Exception:  # exit non-zero even without --python-exit-code
        import traceback

        traceback.print_exc()
        sys.exit(1)
