"""Bench (issue 12): Blender's Suzanne converted by the add-on's Convert (Automatic), timed.

    blender -b --factory-startup --python bench/bench_suzanne.py -- [RESOLUTION ...]

Suzanne is open (her eyes are separate parts and her mesh has border edges), so Automatic
takes the winding-number route. Prints, per resolution, the wall time of the operator
(EXEC_DEFAULT: data from Blender, conversion, object creation), the route and the sphere count.
"""

import os
import sys
import time

import bpy

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get("UOS_BUILD_DIR", os.path.join(REPO, "build"))
for path in (os.path.join(BUILD, "python"), os.path.join(REPO, "addon")):
    sys.path.insert(0, path)
sys.dont_write_bytecode = True

import addon_utils  # noqa: E402

addon_utils.enable("union_of_spheres", default_set=True)
argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
resolutions = [int(a) for a in argv] or [64, 128]
for resolution in resolutions:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon_utils.enable("union_of_spheres", default_set=True)
    bpy.ops.mesh.primitive_monkey_add()
    monkey = bpy.context.active_object
    faces = len(monkey.data.polygons)
    t0 = time.perf_counter()
    result = bpy.ops.object.uos_convert('EXEC_DEFAULT', source='AUTO', resolution=resolution)
    seconds = time.perf_counter() - t0
    made = [o for o in bpy.data.objects if o.name.endswith(" UoS")]
    count = made[0].get("uos_sphere_count", 0) if made else 0
    method = made[0].get("uos_method", "?") if made else "?"
    print(f"suzanne ({faces} faces) at {resolution}: {result}, {count} spheres by {method} in {seconds:.2f} s")
