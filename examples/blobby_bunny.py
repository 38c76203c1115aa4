"""Convert, simplify and render the Stanford bunny as blobby metaballs with Cycles.

    blender -b --factory-startup --python examples/blobby_bunny.py -- --out DIR [--count 400]

Enables the add-on from this repository (as ``convert_bunny.py`` does), converts CGAL's
``bunny00.off`` (libcgal-dev's data tarball), fits it to ``--count`` spheres, turns them into
metaballs (*Sphere Set to Metaballs*: each sphere an element whose lone surface is the sphere,
blending with close neighbours, thesis 2.2.4) and renders them. Writes ``DIR/bunny_blobby.png``
(the render), ``DIR/bunny_blobby_mask.png`` and ``DIR/bunny_mesh_mask.png`` (alpha silhouettes
of the metaballs and of the source mesh from the same camera) and prints the silhouettes' IoU.
"""

import argparse
import os
import sys
import time

import bpy
import numpy as np

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import convert_bunny  # noqa: E402  (its add-on loading, bunny and stage)


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="blobby_bunny.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", required=True, help="folder for the PNG files")
    parser.add_argument("--count", type=int, default=400, help="spheres to fit (default 400)")
    parser.add_argument("--samples", type=int, default=32, help="Cycles samples (default 32)")
    parser.add_argument("--width", type=int, default=480)
    parser.add_argument("--height", type=int, default=360)
    return parser.parse_args(argv)


def alpha_mask(scene, path, visible, hidden):
    """Render a transparent-film silhouette of ``visible`` (``hidden`` hidden) to ``path``."""
    for obj in hidden:
        obj.hide_render = True
    for obj in visible:
        obj.hide_render = False
    ground = scene.objects.get("Ground")
    if ground is not None:
        ground.hide_render = True
    samples, transparent = scene.cycles.samples, scene.render.film_transparent
    scene.cycles.samples = 4
    scene.render.film_transparent = True
    scene.render.image_settings.color_mode = 'RGBA'
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    scene.cycles.samples, scene.render.film_transparent = samples, transparent
    if ground is not None:
        ground.hide_render = False
    image = bpy.data.images.load(path)
    pixels = np.array(image.pixels[:]).reshape(image.size[1], image.size[0], 4)
    bpy.data.images.remove(image)
    return pixels[:, :, 3] > 0.5


def main():
    args = parse_args()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    convert_bunny.enable_addon()
    scene = bpy.context.scene
    convert_bunny.clear_scene()
    bunny = convert_bunny.load_bunny(scene)
    for obj in scene.objects:
        obj.select_set(obj == bunny)
    bpy.context.view_layer.objects.active = bunny

    start = time.perf_counter()
    if bpy.ops.object.uos_convert(resolution=96) != {'FINISHED'}:
        sys.exit("blobby_bunny: conversion failed")
    dense = bpy.context.active_object
    if bpy.ops.object.uos_simplify(mode='FIT', count=args.count) != {'FINISHED'}:
        sys.exit("blobby_bunny: simplification failed")
    spheres = bpy.context.active_object
    if bpy.ops.object.uos_sphere_set_to_metaballs() != {'FINISHED'}:
        sys.exit("blobby_bunny: metaballs failed")
    blobs = bpy.context.active_object
    seconds = time.perf_counter() - start
    for obj in (bunny, dense, spheres):
        obj.hide_render = True
        obj.hide_set(True)

    convert_bunny.stage(scene, spheres, args)
    png = os.path.join(out, "bunny_blobby.png")
    scene.render.filepath = png
    render_start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    render_seconds = time.perf_counter() - render_start

    blob_mask = alpha_mask(scene, os.path.join(out, "bunny_blobby_mask.png"), [blobs], [bunny])
    mesh_mask = alpha_mask(scene, os.path.join(out, "bunny_mesh_mask.png"), [bunny], [blobs])
    iou = float((blob_mask & mesh_mask).sum() / max(1, (blob_mask | mesh_mask).sum()))
    print("blobby_bunny: summary")
    print(f"  spheres:          {spheres['uos_sphere_count']} -> {len(blobs.data.elements)} metaball elements")
    print(f"  convert, fit and metaballs seconds: {seconds:.2f}")
    print(f"  render seconds:   {render_seconds:.2f}")
    print(f"  silhouette IoU:   {iou:.4f}")
    print(f"  wrote {png}")


if __name__ == "__main__":
    try:
        main()
    except Exception:
        import traceback

        traceback.print_exc()
        sys.exit(1)
