"""Tests that need a window: undo of Convert, Simplify and Morph; Convert invoked from the UI
running in the background and stopped by Esc; View Selected framing a sphere set; a
screenshot of the sidebar panel. Run in a windowed Blender under Xvfb (Blender 3.4; the bpy wheels have no
window):

    bash scripts/test-windowed.sh   # xvfb-run ... blender --factory-startup --enable-event-simulate START.blend --python THIS

Each step runs from a timer on the main thread with the 3D view as context. An operator
called from Python pushes no undo step of its own (the UI pushes one when an operator
finishes), so each step pushes it as the UI would (``ed.undo_push``, named after the
operator); what is tested is that undo then brings the scene back. ``UOS_BUILD_DIR`` (default ``<repo>/build``) holds the
module; the screenshot is kept as ``$UOS_BUILD_DIR/windowed/sidebar.png`` (a CI artifact).
Blender exits 0 when every check held, 1 otherwise (with the failures printed).
"""

import os
import sys
import traceback

import bpy

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD_DIR = os.path.abspath(os.environ.get("UOS_BUILD_DIR", os.path.join(REPO, "build")))
SHOT = os.path.join(BUILD_DIR, "windowed", "sidebar.png")
for path in (os.path.join(BUILD_DIR, "python"), os.path.join(REPO, "addon")):
    sys.path.insert(0, path)

failures = []
passed = []


def check(condition, what):
    (passed if condition else failures).append(what)
    print(f"windowed: {'ok  ' if condition else 'FAIL'} {what}", flush=True)


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == 'VIEW_3D')
    return {"window": window, "area": area}


def select(*objects):
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)
    for obj in objects:
        obj.select_set(True)
    bpy.context.view_layer.objects.active = objects[-1]


def scene_state():
    return sorted(bpy.data.objects.keys()), len(bpy.data.meshes)


def sphere_count(name):
    return len(bpy.data.objects[name].data.vertices)


# Each step returns nothing, or AGAIN to be run again 0.5 s later; state is kept here between steps.
AGAIN = "again"
state = {}


def step_convert():
    bpy.ops.ed.undo_push(message="windowed tests start")
    state["start"] = scene_state()
    select(bpy.data.objects["Cube"])
    check(bpy.ops.object.uos_convert('EXEC_DEFAULT', resolution=16) == {'FINISHED'}, "Convert runs")
    bpy.ops.ed.undo_push(message="Convert to Union of Spheres")
    check("Cube UoS" in bpy.data.objects, "Convert made 'Cube UoS'")


def step_undo_convert():
    check(bpy.ops.ed.undo() == {'FINISHED'}, "undo after Convert")
    check(scene_state() == state["start"], "undo of Convert: the scene is back (objects and meshes)")


def step_simplify():
    select(bpy.data.objects["Cube"])
    bpy.ops.object.uos_convert('EXEC_DEFAULT', resolution=16)
    bpy.ops.ed.undo_push(message="Convert to Union of Spheres")
    state["dense"] = sphere_count("Cube UoS")
    state["before_simplify"] = scene_state()
    select(bpy.data.objects["Cube UoS"])
    check(bpy.ops.object.uos_simplify('EXEC_DEFAULT', mode='COUNT', count=40, in_place=True) == {'FINISHED'},
          "Simplify in place runs")
    bpy.ops.ed.undo_push(message="Simplify Sphere Set")
    check(sphere_count("Cube UoS") < state["dense"], "Simplify reduced the spheres")


def step_undo_simplify():
    check(bpy.ops.ed.undo() == {'FINISHED'}, "undo after Simplify")
    check(scene_state() == state["before_simplify"] and sphere_count("Cube UoS") == state["dense"],
          "undo of Simplify: the dense spheres are back")


def step_morph():
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0, location=(4.0, 0.0, 0.0))
    bpy.ops.ed.undo_push(message="Add UV Sphere")
    state["before_morph"] = scene_state()
    select(bpy.data.objects["Cube"], bpy.data.objects["Sphere"])
    ok = bpy.ops.object.uos_morph('EXEC_DEFAULT', order="Cube;Sphere", resolution=16, sphere_budget=60)
    check(ok == {'FINISHED'}, "Morph runs")
    bpy.ops.ed.undo_push(message="Morph Between Objects")
    check(len(bpy.data.objects) > len(state["before_morph"][0]), "Morph made objects")


def step_undo_morph():
    check(bpy.ops.ed.undo() == {'FINISHED'}, "undo after Morph")
    check(scene_state() == state["before_morph"], "undo of Morph: the scene is back")


def _jobs():
    return sys.modules["union_of_spheres.jobs"]


def step_modal_convert():
    """Convert as the UI invokes it: a job of several seconds (Suzanne, subdivided once, by ray
    casting at 256 rays across) that returns at once and runs in the background."""
    bpy.ops.mesh.primitive_monkey_add(location=(0.0, -4.0, 0.0))
    monkey = bpy.context.active_object
    monkey.modifiers.new("Subdivision", 'SUBSURF').levels = 1
    bpy.ops.ed.undo_push(message="Add Monkey")
    state["before_modal"] = scene_state()
    select(monkey)
    result = bpy.ops.object.uos_convert('INVOKE_DEFAULT', source='RAYCAST', resolution=256)
    check(result == {'RUNNING_MODAL'}, f"Convert invoked from the UI runs in the background ({result})")
    running = _jobs().running()
    check(len(running) == 1, "one background job is running")
    state["job"] = running[-1] if running else None


def step_modal_escape():
    job = state["job"]
    check(job is not None and not job.done, "the conversion is still running while the window is alive")
    window = bpy.context.window_manager.windows[0]
    window.event_simulate(type='ESC', value='PRESS')
    window.event_simulate(type='ESC', value='RELEASE')


def step_modal_cancelled():
    job = state["job"]
    check(job.state.cancel_requested, "Esc asked the job to cancel")
    check(job.done and job.result == {'CANCELLED'}, f"the job ended cancelled ({job.result})")
    if job.done and job.state.cancelled_at is not None:
        stopped = job.finished_at - job.state.cancelled_at
        check(stopped <= 0.5, f"it stopped {stopped:.3f} s after Esc (at most 0.5 s)")
    check(scene_state() == state["before_modal"], "after Esc the scene is as it was")
    check(not _jobs().running(), "no job is left running")
    select(bpy.data.objects["Suzanne"])
    result = bpy.ops.object.uos_convert('INVOKE_DEFAULT', source='WINDING', resolution=24)
    state["finishing"] = _jobs().running()
    check(result in ({'RUNNING_MODAL'}, {'FINISHED'}), f"a short Convert invoked from the UI starts ({result})")


def step_modal_finished():
    if any(not job.done for job in state["finishing"]) and state.setdefault("waits", 0) < 40:
        state["waits"] += 1
        return AGAIN  # give it up to 20 s more
    for job in state["finishing"]:
        check(job.done and job.result == {'FINISHED'}, f"the short background Convert finished ({job.result})")
    check("Suzanne UoS" in bpy.data.objects, "it made 'Suzanne UoS' on the main thread")


def _frame(obj):
    """(view location, view distance) after View Selected on ``obj`` alone."""
    ctx = view3d()
    area = ctx["area"]
    region = next(r for r in area.regions if r.type == 'WINDOW')
    view = area.spaces[0].region_3d
    view.view_location = (40.0, -30.0, 25.0)  # somewhere else first
    view.view_distance = 300.0
    select(obj)
    with bpy.context.temp_override(window=ctx["window"], area=area, region=region):
        bpy.ops.view3d.view_selected()
    return tuple(view.view_location), float(view.view_distance)


def step_view_selected():
    """A sphere set frames like the mesh it was made from (its evaluated geometry is instances,
    whose bounds the display group's corner points give)."""
    bpy.context.preferences.view.smooth_view = 0  # jump, do not animate
    (cx, cy, cz), cube_distance = _frame(bpy.data.objects["Cube"])
    (ux, uy, uz), spheres_distance = _frame(bpy.data.objects["Cube UoS"])
    off = ((ux - cx) ** 2 + (uy - cy) ** 2 + (uz - cz) ** 2) ** 0.5
    check(off < 0.2, f"View Selected centres the sphere set where it centres the cube ({off:.3f} apart)")
    check(0.8 * cube_distance < spheres_distance < 1.25 * cube_distance,
          f"View Selected frames the sphere set as the cube (distance {spheres_distance:.2f} vs {cube_distance:.2f})")


def step_sidebar():
    """Show the sidebar with the add-on's tab; count the panel's draws."""
    from union_of_spheres import ui

    ctx = view3d()
    ctx["area"].spaces[0].show_region_ui = True
    select(bpy.data.objects["Cube UoS"])
    panel = ui.VIEW3D_PT_uos
    sidebar = next(r for r in ctx["area"].regions if r.type == 'UI')
    if hasattr(sidebar, "active_panel_category"):  # 4.x
        sidebar.active_panel_category = panel.bl_category
    else:  # 3.4 cannot choose the tab from Python: show the panel under the first tab
        state["category"] = panel.bl_category
        bpy.utils.unregister_class(panel)
        panel.bl_category = "Item"
        bpy.utils.register_class(panel)
    state["draws"] = []
    labels = state.setdefault("labels", [])
    draw = panel.draw

    def counting_draw(self, context):
        state["draws"].append(1)
        draw(self, context)
        labels.append(self.bl_label)

    panel.draw = counting_draw
    ctx["area"].tag_redraw()


def step_screenshot():
    os.makedirs(os.path.dirname(SHOT), exist_ok=True)
    if os.path.exists(SHOT):
        os.remove(SHOT)
    with bpy.context.temp_override(**view3d()):
        bpy.ops.screen.screenshot(filepath=SHOT)
    check(os.path.getsize(SHOT) > 10000, f"screenshot written ({SHOT})")
    check(len(state["draws"]) > 0, "the Union of Spheres panel was drawn")
    check("Union of Spheres" in state["labels"], "its label is 'Union of Spheres'")
    image = bpy.data.images.load(SHOT)
    try:
        width, height = image.size
        pixels = image.pixels[:]
        area = view3d()["area"]
        sidebar = next(r for r in area.regions if r.type == 'UI')
        # The sidebar's pixels in the screenshot (origin bottom left, as region.x/y).
        values = []
        for y in range(sidebar.y + 10, sidebar.y + sidebar.height - 10, 7):
            for x in range(sidebar.x + 10, sidebar.x + sidebar.width - 10, 7):
                if 0 <= x < width and 0 <= y < height:
                    values.append(pixels[4 * (y * width + x)])
        mean = sum(values) / max(len(values), 1)
        spread = (sum((v - mean) ** 2 for v in values) / max(len(values), 1)) ** 0.5
        check(len(values) > 100 and spread > 0.02, f"the sidebar is not blank (spread of grey {spread:.3f})")
    finally:
        bpy.data.images.remove(image)


STEPS = [step_convert, step_undo_convert, step_simplify, step_undo_simplify, step_morph, step_undo_morph,
         step_modal_convert, step_modal_escape, step_modal_cancelled, step_modal_finished,
         step_view_selected, step_sidebar, step_screenshot]


def run_next():
    if not STEPS:
        print(f"windowed: {len(passed)} passed, {len(failures)} failed", flush=True)
        for what in failures:
            print(f"windowed: FAILED {what}", flush=True)
        os._exit(1 if failures else 0)
    step = STEPS.pop(0)
    try:
        with bpy.context.temp_override(**view3d()):
            if step() == AGAIN:
                STEPS.insert(0, step)
    except Exception:
        traceback.print_exc()
        failures.append(f"{step.__name__} raised")
        STEPS.clear()
    return 0.5


def main():
    import addon_utils

    module = addon_utils.enable("union_of_spheres", default_set=True)
    if module is None:
        print("windowed: could not enable the add-on", flush=True)
        os._exit(2)
    print(f"windowed: Blender {bpy.app.version_string}, add-on from {module.__file__}", flush=True)
    bpy.app.timers.register(run_next, first_interval=1.0)


main()
