# SPDX-License-Identifier: GPL-3.0-or-later
"""Run the native work of an operator under one progress bar, before any scene change,
here and now or on a worker thread.

An operator's ``_execute(context)`` is a *work generator*: it reads Blender data on the main
thread and ``yield``s each piece of native work as a callable that touches no bpy data (it
gets the callable's result back, or its exception raised at the ``yield``); it then creates
objects on the main thread and returns the operator's result. :func:`run` drives it
synchronously (``execute``: scripts, redo); :class:`BackgroundJob` runs each callable on a
worker thread while the window stays alive (``invoke`` of :class:`BackgroundOperator`), and
Esc cancels through the native progress callback (``uos.Cancelled``).

Operators compute everything first (:func:`compute_all`) and only then create or modify
objects, so a failure or a cancel leaves the scene as it was.
"""

import threading
import time
import traceback

import bpy

from . import mesh_data, native


class JobState:
    """What a running job shares between its worker and the main thread: the progress bar's
    value and stage, the object being computed, and whether cancelling was asked for."""

    def __init__(self):
        self.value = 0.0
        self.stage = ""
        self.subject = ""
        self.cancel_requested = False
        self.cancelled_at = None  # time.perf_counter() of the request

    def cancel(self):
        if not self.cancel_requested:
            self.cancel_requested = True
            self.cancelled_at = time.perf_counter()


class _Progress:
    """Feeds the ``uos`` progress callback into the window manager's progress bar.

    ``uos`` reports one fraction of each call's whole work, rising from 0 to 1 across its
    stages. Object ``index`` of ``count`` occupies [index / count, (index + 1) / count] of
    the bar (:meth:`start`); work that makes several ``uos`` calls for one object gives each
    call its :meth:`part` of that share. The bar never moves back.
    Calls from threads other than the one that created it only record the value in
    ``state`` (bpy must not be touched from other threads; the modal operator shows it).
    Returns False, which makes ``uos`` raise ``uos.Cancelled``, once ``state`` is cancelled.
    """

    def __init__(self, window_manager, count, state=None):
        self.window_manager = window_manager
        self.count = max(count, 1)
        self.index = 0
        self.stage = ""
        self.value = 0.0
        self.state = state if state is not None else JobState()
        self.thread = threading.get_ident()

    def start(self, index):
        """Begin object ``index``."""
        self.index = index

    def part(self, lo, hi):
        """The callback of one ``uos`` call that is the part ``lo``..``hi`` (fractions) of the
        object's work; it has :meth:`part` too."""
        return _Part(self, lo, hi)

    def __call__(self, stage, within):
        """``within``: the fraction of the current object's work done."""
        try:
            self.stage = stage
            within = min(max(float(within), 0.0), 1.0)
            self.value = max(self.value, (self.index + within) / self.count)
            self.state.value, self.state.stage = self.value, stage
            if threading.get_ident() == self.thread:
                self.window_manager.progress_update(self.value)
        except Exception:  # never let the bar break a conversion
            pass
        return not self.state.cancel_requested


class _Part:
    """A ``uos`` progress callback for the part ``lo``..``hi`` of an object's work."""

    def __init__(self, progress, lo, hi):
        self.progress, self.lo, self.hi = progress, lo, hi

    def part(self, lo, hi):
        span = self.hi - self.lo
        return _Part(self.progress, self.lo + lo * span, self.lo + hi * span)

    def __call__(self, stage, fraction):
        try:
            fraction = min(max(float(fraction), 0.0), 1.0)
        except (TypeError, ValueError):
            fraction = 0.0
        return self.progress(stage, self.lo + fraction * (self.hi - self.lo))


def run(work):
    """Drive the work generator ``work`` to its end on this thread: each callable it yields
    is called here, its result sent back (or its exception raised into the generator).

    :returns: what the generator returns.
    """
    try:
        piece = next(work)
        while True:
            try:
                result = piece()
            except Exception as ex:
                piece = work.throw(ex)
            else:
                piece = work.send(result)
    except StopIteration as stop:
        return stop.value


class BackgroundJob:
    """Drives a work generator from the main thread, each callable it yields running on a
    worker thread. :meth:`poll` advances it when the worker is done. Once ``state`` is
    cancelled, ``uos.Cancelled`` is raised into the generator at the next poll, without
    waiting for the worker: the operator ends at once, and the native work, whose result is
    thrown away, stops by itself at its next progress report (which returns False)."""

    def __init__(self, work, state, cancelled):
        """``cancelled``: the exception type to raise into ``work`` (``uos.Cancelled``)."""
        self.work = work
        self.state = state
        self.cancelled = cancelled
        self.thread = None
        self.outcome = None  # [(ok, value)] of the current worker, once it has finished
        self.abandoned = []  # workers left to stop by themselves after a cancel
        self.done = False
        self.result = None
        self.finished_at = None  # time.perf_counter() when the generator returned
        self._advance(lambda: next(work))

    def _advance(self, step):
        try:
            piece = step()
        except StopIteration as stop:
            self.done, self.result = True, stop.value
            self.finished_at = time.perf_counter()
            return
        outcome = self.outcome = []  # this worker's own box: an abandoned one writes only there

        def worker():
            try:
                outcome.append((True, piece()))
            except Exception as ex:
                outcome.append((False, ex))

        self.thread = threading.Thread(target=worker, name="uos worker", daemon=True)
        self.thread.start()

    def poll(self, timeout=0.0):
        """Advance if the worker has finished (waiting up to ``timeout`` seconds for it).

        :returns: True once the generator has returned (its value is ``result``).
        :raises: whatever the generator raises.
        """
        if self.done:
            return True
        if not self.state.cancel_requested:
            self.thread.join(timeout)
        if self.state.cancel_requested:
            if self.thread.is_alive():
                self.abandoned.append(self.thread)
            ok, value = False, self.cancelled("cancelled")
        elif self.thread.is_alive():
            return False
        else:
            ok, value = self.outcome[0]
        if ok:
            self._advance(lambda: self.work.send(value))
        else:
            self._advance(lambda: self.work.throw(value))
        return self.done


def _guarded(operator, uos, work, cancelled, failed, errors):
    """(True, what the work generator ``work`` returns), or (False, None) after reporting one
    error: ``cancelled`` for ``uos.Cancelled``, ``failed + ": " + message`` for
    ``uos.UosError`` and ``errors``, with the exception type for anything else."""
    try:
        return True, (yield from work)
    except uos.Cancelled:
        operator.report({'ERROR'}, cancelled)
    except (uos.UosError, *errors) as ex:
        operator.report({'ERROR'}, f"{failed}: {ex}")
    except Exception as ex:
        traceback.print_exc()
        operator.report({'ERROR'}, f"{failed}: {type(ex).__name__}: {ex}")
    return False, None


def job_state(operator):
    """The :class:`JobState` of the job ``operator`` runs in the background, else a new one."""
    state = getattr(operator, "uos_state", None)
    return state if state is not None else JobState()


def compute_all(operator, window_manager, uos, objects, compute, *, cancelled, failed, errors=()):
    """Work generator: ``[(yield from compute(obj, progress)) for obj in objects]`` under one
    progress bar (``compute`` is a work generator too).

    ``compute`` passes ``progress`` to its ``uos`` call, or ``progress.part(lo, hi)`` to each
    of several.
    On the first failure, reports one error naming the object and returns ``None``:
    ``cancelled.format(name)`` for ``uos.Cancelled``, ``failed.format(name) + ": " + message``
    for ``uos.UosError`` and the given ``errors``, with the exception type for anything else.
    """
    state = job_state(operator)
    progress = _Progress(window_manager, len(objects), state)
    results = []
    window_manager.progress_begin(0.0, 1.0)
    try:
        for index, obj in enumerate(objects):
            progress.start(index)
            state.subject = obj.name
            ok, result = yield from _guarded(operator, uos, compute(obj, progress),
                                             cancelled.format(obj.name), failed.format(obj.name), errors)
            if not ok:
                return None
            results.append(result)
    finally:
        window_manager.progress_end()
    return results


def compute_one(operator, window_manager, uos, compute, *, cancelled, failed, errors=()):
    """Work generator: ``compute(progress)`` (a work generator) under a progress bar, for
    work that is not per object; like :func:`compute_all`, returns
    ``None`` after reporting ``cancelled`` or ``failed + ": " + message``."""
    progress = _Progress(window_manager, 1, job_state(operator))
    window_manager.progress_begin(0.0, 1.0)
    try:
        ok, result = yield from _guarded(operator, uos, compute(progress), cancelled, failed, errors)
    finally:
        window_manager.progress_end()
    return result if ok else None


def off_main(call):
    """Work generator of one piece of work: ``call()``, run where the driver runs work (a
    worker thread in the background). ``call`` must not touch bpy data."""
    return (yield call)


def create_all(make, items):
    """``[make(item) for item in items]``, all or nothing: when one fails, the objects made so
    far are removed with their data and actions (``make`` cleans up after itself) and the
    error is raised again."""
    created = []
    try:
        for item in items:
            created.append(make(item))
    except Exception:
        for obj in created:  # leave the scene as it was
            mesh_data.remove_new_object(obj)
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
    """Run the work generator ``operator._execute(context)`` here and now; an unexpected
    exception is reported as one error (``label`` failed: ...) and cancels, never raising
    into Blender."""
    try:
        return run(operator._execute(context))
    except Exception as ex:  # last line of defence
        traceback.print_exc()
        operator.report({'ERROR'}, f"{label} failed: {type(ex).__name__}: {ex}")
        return {'CANCELLED'}


# Events a running job lets through: looking around the viewport changes no data. Every
# other event is held back, so nothing the job reads or will write changes under it.
_NAVIGATION = {'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE',
               'TRACKPADPAN', 'TRACKPADZOOM', 'NDOF_MOTION', 'WINDOW_DEACTIVATE'}


_RUNNING = []


def running():
    """The :class:`BackgroundJob` of every operator running in the background now."""
    return list(_RUNNING)


class BackgroundOperator:
    """Mixin for operators whose ``_execute(context)`` is a work generator.

    ``execute`` (scripts, ``EXEC_DEFAULT``, redo) runs it synchronously. ``invoke`` (the UI)
    runs its native work on a worker thread: the window keeps redrawing, the status bar and
    the cursor show the progress, and Esc or right-click cancels (the scene stays as it was,
    and the report says so). Objects are created on the main thread at the end.
    """

    def execute(self, context):
        return guarded_execute(self, context, self.bl_label)

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            cancelled = native.load().Cancelled
        except native.NativeMissing:  # _execute reports it and yields no work
            cancelled = _NoCancel
        self.uos_state = JobState()
        try:
            self.uos_job = BackgroundJob(self._execute(context), self.uos_state, cancelled)
        except Exception as ex:
            traceback.print_exc()
            self.report({'ERROR'}, f"{self.bl_label} failed: {type(ex).__name__}: {ex}")
            return {'CANCELLED'}
        if self.uos_job.done:
            return self.uos_job.result
        wm = context.window_manager
        _RUNNING.append(self.uos_job)
        self.uos_timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        self._show_progress(context)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        if event.type in {'ESC', 'RIGHTMOUSE'} and event.value == 'PRESS':
            self.uos_state.cancel()
        elif event.type != 'TIMER':
            return {'PASS_THROUGH'} if event.type in _NAVIGATION else {'RUNNING_MODAL'}
        try:
            done = self.uos_job.poll()
        except Exception as ex:  # last line of defence
            traceback.print_exc()
            self._end(context)
            self.report({'ERROR'}, f"{self.bl_label} failed: {type(ex).__name__}: {ex}")
            return {'CANCELLED'}
        if not done:
            self._show_progress(context)
            return {'RUNNING_MODAL'}
        self._end(context)
        return self.uos_job.result

    def cancel(self, context):
        """Blender ends the operator (the window closes): stop the work and clean up."""
        self.uos_state.cancel()
        self._end(context)

    def _show_progress(self, context):
        state = self.uos_state
        doing = f"'{state.subject}': " if state.subject else ""
        stage = f"{state.stage} " if state.stage else ""
        text = (f"{self.bl_label}: {doing}{stage}{100 * state.value:.0f}%"
                + (" - cancelling..." if state.cancel_requested else " (Esc to cancel)"))
        try:
            context.window_manager.progress_update(state.value)
            context.workspace.status_text_set(text)
        except Exception:  # never let the display stop the job
            pass

    def _end(self, context):
        if self.uos_job in _RUNNING:
            _RUNNING.remove(self.uos_job)
        timer = getattr(self, "uos_timer", None)
        if timer is not None:
            context.window_manager.event_timer_remove(timer)
            self.uos_timer = None
        try:
            context.workspace.status_text_set(None)
        except Exception:
            pass


class _NoCancel(Exception):
    """Stands in for ``uos.Cancelled`` when the module could not be loaded (then no work runs)."""
