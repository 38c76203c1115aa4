"""Long work off the main thread (jobs.BackgroundJob, what the operators' modal path runs
when invoked from the UI): the same result as the synchronous path, and a cancel that stops
a conversion of several seconds within 0.5 s, leaving the scene as it was. The real modal
path, with an Esc event, runs in a window: tests/windowed/run_windowed.py."""

import sys
import threading
import time

import bpy
import pytest

from bl_helpers import ADDON, select_only, sphere_objects


def stand_for_convert(reports, **options):
    """The Convert operator's methods on plain attributes (no RNA instance headless)."""
    operators = sys.modules[ADDON + ".operators"]
    conversion = sys.modules[ADDON + ".convert"]
    cls = operators.OBJECT_OT_uos_convert

    class Stand:
        bl_label = cls.bl_label
        _execute = cls._execute
        _convert = cls._convert
        _create_all = cls._create_all
        _make_object = staticmethod(cls._make_object)
        reduce = cls.reduce
        mode_value = cls.mode_value

        def report(self, kind, message):
            reports.append((set(kind), message))

    stand = Stand()
    for name, value in vars(conversion.ConvertOptions(**options)).items():
        setattr(stand, name, value)
    stand.simplify, stand.measure = 'NONE', False
    return stand


def run_in_background(stand, uos, cancel_after=None):
    """Drive ``stand._execute`` as the modal operator does (poll from this, the main thread);
    cancel ``cancel_after`` seconds in. (result, seconds from the cancel to the end, threads
    that ran the native work, the job)."""
    jobs = sys.modules[ADDON + ".jobs"]
    state = jobs.JobState()
    stand.uos_state = state
    workers = set()
    call = uos.convert_mesh

    def recording(*args, **kwargs):
        workers.add(threading.get_ident())
        return call(*args, **kwargs)

    uos.convert_mesh = recording
    try:
        job = jobs.BackgroundJob(stand._execute(bpy.context), state, uos.Cancelled)
        start = time.perf_counter()
        while not job.poll(timeout=0.02):
            if cancel_after is not None and time.perf_counter() - start > cancel_after:
                state.cancel()
        stopped = time.perf_counter() - state.cancelled_at if state.cancel_requested else None
    finally:
        uos.convert_mesh = call
    return job.result, stopped, workers, job


def monkey(subdivisions):
    bpy.ops.mesh.primitive_monkey_add(location=(0.0, 0.0, 0.0))
    obj = bpy.context.active_object
    if subdivisions:
        modifier = obj.modifiers.new("Subdivision", 'SUBSURF')
        modifier.levels = subdivisions
    return obj


def test_background_conversion_matches_the_synchronous_one(factory_scene, uos, addon):
    obj = monkey(0)
    select_only(obj)
    assert bpy.ops.object.uos_convert(source='WINDING', resolution=32) == {'FINISHED'}
    expected = len(bpy.context.active_object.data.vertices)
    for made in sphere_objects():
        bpy.data.objects.remove(made)
    select_only(obj)
    reports = []
    result, stopped, workers, _job = run_in_background(stand_for_convert(reports, source='WINDING', resolution=32),
                                                       uos)
    assert result == {'FINISHED'} and stopped is None
    assert workers and threading.get_ident() not in workers  # the native work ran off the main thread
    made = sphere_objects()
    assert len(made) == 1 and len(made[0].data.vertices) == expected
    assert not [m for kind, m in reports if 'ERROR' in kind]


def test_cancel_stops_a_long_conversion_within_half_a_second(factory_scene, uos, addon):
    obj = monkey(1)
    select_only(obj)
    before = sorted(bpy.data.objects.keys()), len(bpy.data.meshes)
    reports = []
    # Ray casting Suzanne at 256 rays across takes several seconds; cancel 1 s in.
    stand = stand_for_convert(reports, source='RAYCAST', resolution=256)
    result, stopped, _workers, job = run_in_background(stand, uos, cancel_after=1.0)
    assert result == {'CANCELLED'}
    assert stopped is not None and stopped <= 0.5, f"stopped {stopped:.3f} s after the cancel"
    # The native work left behind stops by itself: its next progress report returns False.
    for worker in job.abandoned:
        worker.join(60.0)
        assert not worker.is_alive(), "the native work did not stop after the cancel"
    errors = [m for kind, m in reports if 'ERROR' in kind]
    assert len(errors) == 1 and "was cancelled; nothing was created" in errors[0] and "'Suzanne'" in errors[0]
    assert (sorted(bpy.data.objects.keys()), len(bpy.data.meshes)) == before


def test_operators_invoked_without_a_window_run_synchronously(factory_scene, uos, addon):
    """Headless (no window), INVOKE_DEFAULT runs the work here and now, like EXEC_DEFAULT."""
    select_only(bpy.data.objects["Cube"])
    assert bpy.ops.object.uos_convert('INVOKE_DEFAULT', resolution=16) == {'FINISHED'}
    assert len(sphere_objects()) == 1


@pytest.mark.parametrize("name", ["uos_convert", "uos_simplify", "uos_morph", "uos_mesh_from_spheres",
                                  "uos_sphere_set_to_metaballs", "uos_shape_distance",
                                  "uos_register_to_active", "uos_measure"])
def test_long_operators_run_in_the_background_from_the_ui(addon, name):
    jobs = sys.modules[ADDON + ".jobs"]
    idname = "OBJECT_OT_" + name
    cls = next(c for c in jobs.BackgroundOperator.__subclasses__() if c.__name__ == idname)
    assert cls.invoke is jobs.BackgroundOperator.invoke and cls.modal is jobs.BackgroundOperator.modal
