# SPDX-License-Identifier: GPL-3.0-or-later
"""Run the native work for every selected object under one progress bar, before any change.

Operators compute everything first (:func:`compute_all`) and only then create or modify
objects, so a failure or a cancel leaves the scene as it was.
"""

import threading
import traceback

import bpy


class _Progress:
    """Feeds the ``uos`` progress callback into the window manager's progress bar.

    ``uos`` reports each stage from 0 to 1 in turn; object ``index`` of ``count``
    occupies [index / count, (index + 1) / count] of the bar, split evenly over
    the ``stages`` expected for it (:meth:`start`). The bar never moves back.
    Calls from threads other than the one that created it only record the
    stage (bpy must not be touched from other threads).
    """

    def __init__(self, window_manager, count):
        self.window_manager = window_manager
        self.count = max(count, 1)
        self.index = 0
        self.stages = 1
        self.seen = []
        self.stage = ""
        self.value = 0.0
        self.thread = threading.get_ident()

    def start(self, index, stages):
        """Begin object ``index``, whose conversion reports ``stages`` stages."""
        self.index = index
        self.stages = max(stages, 1)
        self.seen = []

    def __call__(self, stage, fraction):
        try:
            self.stage = stage
            if stage not in self.seen:
                self.seen.append(stage)
            done = len(self.seen) - 1 + min(max(float(fraction), 0.0), 1.0)
            within = min(done / max(self.stages, len(self.seen)), 1.0)
            self.value = max(self.value, (self.index + within) / self.count)
            if threading.get_ident() == self.thread:
                self.window_manager.progress_update(self.value)
        except Exception:  # never let the bar break a conversion
            pass
        return True


def _guarded(operator, uos, call, cancelled, failed, errors):
    """(True, ``call()``), or (False, None) after reporting one error: ``cancelled`` for
    ``uos.Cancelled``, ``failed + ": " + message`` for ``uos.UosError`` and ``errors``, with
    the exception type for anything else."""
    try:
        return True, call()
    except uos.Cancelled:
        operator.report({'ERROR'}, cancelled)
    except (uos.UosError, *errors) as ex:
        operator.report({'ERROR'}, f"{failed}: {ex}")
    except Exception as ex:
        traceback.print_exc()
        operator.report({'ERROR'}, f"{failed}: {type(ex).__name__}: {ex}")
    return False, None


def compute_all(operator, window_manager, uos, objects, stages, compute, *, cancelled, failed, errors=()):
    """``[compute(obj, progress) for obj in objects]`` under one progress bar.

    ``stages(obj)`` is how many stages ``uos`` reports for ``obj`` (it spreads the bar).
    On the first failure, reports one error naming the object and returns ``None``:
    ``cancelled.format(name)`` for ``uos.Cancelled``, ``failed.format(name) + ": " + message``
    for ``uos.UosError`` and the given ``errors``, with the exception type for anything else.
    """
    progress = _Progress(window_manager, len(objects))
    results = []
    window_manager.progress_begin(0.0, 1.0)
    try:
        for index, obj in enumerate(objects):
            progress.start(index, stages(obj))
            ok, result = _guarded(operator, uos, lambda: compute(obj, progress),
                                  cancelled.format(obj.name), failed.format(obj.name), errors)
            if not ok:
                return None
            results.append(result)
    finally:
        window_manager.progress_end()
    return results


def compute_one(operator, window_manager, uos, stages, compute, *, cancelled, failed, errors=()):
    """``compute(progress)`` under a progress bar of ``stages`` stages, for work that is not
    per object; like :func:`compute_all`, returns ``None`` after reporting ``cancelled`` or
    ``failed + ": " + message``."""
    progress = _Progress(window_manager, 1)
    progress.start(0, stages)
    window_manager.progress_begin(0.0, 1.0)
    try:
        ok, result = _guarded(operator, uos, lambda: compute(progress), cancelled, failed, errors)
    finally:
        window_manager.progress_end()
    return result if ok else None


def create_all(make, items):
    """``[make(item) for item in items]``, all or nothing: when one fails, the objects made so
    far are removed with their meshes and the error is raised again."""
    created = []
    try:
        for item in items:
            created.append(make(item))
    except Exception:
        for obj in created:  # leave the scene as it was
            mesh = obj.data
            bpy.data.objects.remove(obj)
            bpy.data.meshes.remove(mesh)
        raise
    return created


def select_results(context, previous, created):
    """Deselect ``previous``, select ``created`` and make the last one active (objects in
    collections excluded from the view layer are skipped)."""
    for obj in previous:
        try:
            obj.select_set(False)
        except RuntimeError:
            pass
    for obj in created:
        try:
            obj.select_set(True)
        except RuntimeError:  # in a collection excluded from the view layer
            pass
    if created and created[-1].name in context.view_layer.objects:
        context.view_layer.objects.active = created[-1]


def guarded_execute(operator, context, label):
    """``operator._execute(context)``; an unexpected exception is reported as one error
    (``label`` failed: ...) and cancels, never raising into Blender."""
    try:
        return operator._execute(context)
    except Exception as ex:  # last line of defence
        traceback.print_exc()
        operator.report({'ERROR'}, f"{label} failed: {type(ex).__name__}: {ex}")
        return {'CANCELLED'}
