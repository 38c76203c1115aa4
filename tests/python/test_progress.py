"""Progress callbacks, cancellation, exceptions from callbacks, and the GIL."""
import threading
import time

import numpy as np
import pytest

import shapes

MESH_STAGES = ["mesh to level set", "boundary points", "delaunay", "circumspheres", "classify"]


@pytest.fixture(scope="module")
def cube():
    return shapes.box()


def test_progress_reports(uos, cube):
    calls = []

    def cb(stage, fraction):
        calls.append((stage, fraction))

    r = uos.convert_mesh(*cube, resolution=24, progress=cb)  # None return: keep going
    assert len(r.radii) > 0
    assert calls
    for stage, fraction in calls:
        assert type(stage) is str
        assert type(fraction) is float
        assert 0.0 <= fraction <= 1.0
    stages = [s for s, _ in calls]
    assert "delaunay" in stages
    # The stages of the mesh route in pipeline order, one fraction of the whole call rising
    # from 0 to 1 across them: each stage starts where the one before it ended.
    first_seen = list(dict.fromkeys(stages))
    assert first_seen == MESH_STAGES
    fractions = [x for _, x in calls]
    assert fractions[0] == 0.0 and fractions[-1] == 1.0
    assert fractions == sorted(fractions)
    ends = [max(x for st, x in calls if st == s) for s in MESH_STAGES]
    starts = [min(x for st, x in calls if st == s) for s in MESH_STAGES]
    assert all(0.0 < e < 1.0 for e in ends[:-1]), ends
    assert starts[1:] == ends[:-1]


def test_progress_result_unchanged(uos, cube):
    a = uos.convert_mesh(*cube, resolution=24)
    b = uos.convert_mesh(*cube, resolution=24, progress=lambda s, x: True)
    np.testing.assert_array_equal(a.radii, b.radii)


def test_progress_dense_route(uos):
    sdf, _ = shapes.sphere_sdf(20, radius=6.0)
    stages = []
    uos.convert_dense(sdf, progress=lambda s, x: stages.append(s))
    assert "delaunay" in stages and "mesh to level set" not in stages


@pytest.mark.parametrize("stage", MESH_STAGES)
def test_cancel(uos, cube, stage):
    seen = []

    def cb(s, x):
        seen.append(s)
        return s != stage

    with pytest.raises(uos.Cancelled):
        uos.convert_mesh(*cube, resolution=16, progress=cb)
    # Stopped at the asked stage: nothing after it was reported.
    assert seen[-1] == stage
    later = MESH_STAGES[MESH_STAGES.index(stage) + 1:]
    assert not any(s in later for s in seen)


def test_cancel_is_a_uos_error(uos, cube):
    with pytest.raises(uos.UosError):
        uos.convert_mesh(*cube, resolution=16, progress=lambda s, x: False)


def test_cancel_other_routes(uos):
    sdf, _ = shapes.sphere_sdf(16, radius=5.0)
    with pytest.raises(uos.Cancelled):
        uos.convert_dense(sdf, progress=lambda s, x: False)
    v, f = shapes.icosphere(2)
    with pytest.raises(uos.Cancelled):
        uos.convert_mesh(v, f, source="vertices", progress=lambda s, x: False)


def test_cancel_inside_level_set(uos, bunny):
    # A stop asked for in the middle of OpenVDB's scan conversion (fraction strictly
    # between 0 and 1), not only at stage boundaries.
    seen = []

    def cb(s, x):
        seen.append((s, x))
        return not (s == "mesh to level set" and 0 < x < 1)

    with pytest.raises(uos.Cancelled):
        uos.convert_mesh(*bunny, resolution=48, progress=cb)
    assert seen[-1][0] == "mesh to level set" and 0 < seen[-1][1] < 1


def test_work_after_cancel_is_unaffected(uos, cube):
    ref = uos.convert_mesh(*cube, resolution=16)
    with pytest.raises(uos.Cancelled):
        uos.convert_mesh(*cube, resolution=16, progress=lambda s, x: s != "delaunay")
    again = uos.convert_mesh(*cube, resolution=16)
    np.testing.assert_array_equal(ref.centers, again.centers)
    np.testing.assert_array_equal(ref.radii, again.radii)


class Boom(Exception):
    pass


@pytest.mark.parametrize("stage", MESH_STAGES)
def test_exception_in_callback_propagates(uos, cube, stage):
    def cb(s, x):
        if s == stage:
            raise Boom(f"boom at {s}")
        return True

    with pytest.raises(Boom, match=f"boom at {stage}"):
        uos.convert_mesh(*cube, resolution=16, progress=cb)


def test_exception_inside_level_set_propagates(uos, bunny):
    def cb(s, x):
        if s == "mesh to level set" and 0 < x < 1:
            raise Boom("mid level set")
        return True

    with pytest.raises(Boom, match="mid level set"):
        uos.convert_mesh(*bunny, resolution=48, progress=cb)


def test_callback_with_wrong_arity_raises_type_error(uos, cube):
    with pytest.raises(TypeError):
        uos.convert_mesh(*cube, resolution=16, progress=lambda s: True)


def _count_until(event):
    counter = 0
    while not event.is_set():
        counter += 1
    return counter


def _free_counting_rate(seconds=0.3):
    """Loop iterations per second when nothing competes for the GIL."""
    stop = threading.Event()
    timer = threading.Timer(seconds, stop.set)
    t0 = time.perf_counter()
    timer.start()
    n = _count_until(stop)
    return n / (time.perf_counter() - t0)


def test_gil_released_during_convert(uos, bunny):
    v, f = bunny
    free_rate = _free_counting_rate()
    started = threading.Event()
    done = threading.Event()
    result = {}

    def work():
        started.set()
        try:
            result["r"] = uos.convert_mesh(v, f, resolution=96)
        except BaseException as e:  # pragma: no cover - reported below
            result["e"] = e
        finally:
            done.set()

    t = threading.Thread(target=work)
    t0 = time.perf_counter()
    t.start()
    started.wait()
    counter = _count_until(done)
    elapsed = time.perf_counter() - t0
    t.join()
    assert "e" not in result, result.get("e")
    assert len(result["r"].radii) > 10000
    # If convert_mesh held the GIL, this thread could only count during the few ms
    # before the worker entered the module: about 2% of the free rate when a GIL-holding
    # C call is put in its place. Released, it counts at ~45% of it on 2 cores (the
    # library's worker threads compete for the CPU, not for the GIL).
    assert elapsed > 0.3, elapsed
    assert counter > 0.1 * free_rate * elapsed, (counter, elapsed, free_rate)


def _overall(call):
    """(stages in order of first report, fractions) of one call with a recording callback."""
    calls = []
    call(lambda s, x: calls.append((s, x)))
    return list(dict.fromkeys(s for s, _ in calls)), [x for _, x in calls]


def _long_calls(uos, cube, sphere_mesh):
    """Every long call of the module that takes a progress callback, on small inputs."""
    dense = uos.convert_mesh(*sphere_mesh, resolution=24)
    c, r = dense.centers, dense.radii
    other = uos.convert_mesh(*cube, resolution=16)
    scan = uos.ray_cast_mesh(*sphere_mesh, views=6, resolution=32)
    sdf, _ = shapes.sphere_sdf(16, radius=5.0)
    few = uos.simplify(c, r, count=120)  # matching is quadratic: small sets
    few_other = uos.simplify(other.centers, other.radii, count=80)
    pair = [(few.centers, few.radii), (few_other.centers, few_other.radii)]
    return {
        "convert_mesh volume": lambda p: uos.convert_mesh(*cube, source="volume", resolution=24, progress=p),
        "convert_mesh winding": lambda p: uos.convert_mesh(*cube, source="winding", resolution=24, progress=p),
        "convert_mesh vertices": lambda p: uos.convert_mesh(*sphere_mesh, source="vertices", progress=p),
        "convert_mesh raycast": lambda p: uos.convert_mesh(*sphere_mesh, source="raycast", views=6, resolution=32,
                                                           progress=p),
        "convert_scan": lambda p: uos.convert_scan(scan, progress=p),
        "convert_scan winding": lambda p: uos.convert_scan(scan, source="winding", resolution=24, progress=p),
        "convert_dense": lambda p: uos.convert_dense(sdf, progress=p),
        "simplify": lambda p: uos.simplify(c, r, sphericity=0.9, progress=p),
        "simplify count": lambda p: uos.simplify(c, r, count=20, progress=p),
        "fit_spheres": lambda p: uos.fit_spheres(c, r, *sphere_mesh, 12, progress=p),
        "fit_spheres conservative": lambda p: uos.fit_spheres(c, r, *sphere_mesh, 12, conservative=True, progress=p),
        "union_mesh": lambda p: uos.union_mesh(c, r, voxel_size=0.05, progress=p),
        "blobby_mesh": lambda p: uos.blobby_mesh(few.centers, few.radii, 0.05, voxel_size=0.05, progress=p),
        "measure_union": lambda p: uos.measure_union(c, r, progress=p),
        "build_morph": lambda p: uos.build_morph(pair, progress=p),
        "distance_matrix": lambda p: uos.distance_matrix(pair + pair[:1], progress=p),
    }


def test_every_long_call_reports_one_rising_fraction_of_the_whole(uos, cube):
    sphere_mesh = shapes.icosphere(3)
    calls = _long_calls(uos, cube, sphere_mesh)
    for name, call in calls.items():
        stages, fractions = _overall(call)
        assert stages and all(type(s) is str and s for s in stages), name
        assert fractions[-1] == 1.0, (name, fractions[-1])
        assert fractions[0] < 0.5, (name, fractions[0])
        assert fractions == sorted(fractions), (name, [x for x, y in zip(fractions, fractions[1:]) if y < x][:3])
        # Only the end of the whole reaches 1 (a stage that ends is not the end of the call).
        assert fractions.index(1.0) >= len(fractions) - 2 or len(set(stages)) == 1, (name, stages)
