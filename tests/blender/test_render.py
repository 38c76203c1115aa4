"""Cycles renders the sphere set (point cloud spheres with the UoS material)."""

import math

import bpy
import numpy as np

from bl_helpers import select_only

SIZE = 64


def test_cycles_render_is_not_empty(factory_scene, uos, tmp_path):
    scene = factory_scene
    cube = bpy.data.objects["Cube"]
    select_only(cube)
    assert bpy.ops.object.uos_convert(resolution=32) == {'FINISHED'}
    cube.hide_render = True  # only the spheres are rendered

    for name in ("Camera", "Light"):  # our own camera and light, not the startup ones
        bpy.data.objects.remove(bpy.data.objects[name])
    camera = bpy.data.objects.new("Test Camera", bpy.data.cameras.new("Test Camera"))
    camera.location = (6.0, -6.0, 4.5)
    camera.rotation_euler = (math.radians(63), 0.0, math.radians(45))
    scene.collection.objects.link(camera)
    scene.camera = camera
    light_data = bpy.data.lights.new("Test Sun", 'SUN')
    light_data.energy = 4.0
    light = bpy.data.objects.new("Test Sun", light_data)
    light.rotation_euler = (math.radians(40), 0.0, math.radians(30))
    scene.collection.objects.link(light)

    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = 4
    scene.cycles.use_denoising = False
    scene.render.resolution_x = SIZE
    scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = True
    scene.render.image_settings.file_format = 'PNG'
    scene.render.image_settings.color_mode = 'RGBA'
    path = str(tmp_path / "spheres.png")
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)

    image = bpy.data.images.load(path)
    assert tuple(image.size) == (SIZE, SIZE)
    pixels = np.empty(SIZE * SIZE * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    pixels = pixels.reshape(-1, 4)
    covered = pixels[:, 3] > 0.5
    # The background is transparent; the spheres cover a good part of the frame.
    assert 0.05 * SIZE * SIZE < np.count_nonzero(covered) < SIZE * SIZE
    colour = pixels[covered, :3].mean(axis=0)
    assert colour.max() > 0.05  # lit, not black
    assert colour[0] > colour[2]  # the orange UoS Material, not the pink "missing" colour
