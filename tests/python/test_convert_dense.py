"""convert_dense on analytic volumes made with numpy."""
import numpy as np
import pytest

import shapes


@pytest.fixture(scope="module")
def sdf_sphere():
    vs = 0.5
    origin = (-10.0, -7.0, 3.0)
    values, center = shapes.sphere_sdf(40, radius=6.2, voxel_size=vs, origin=origin)
    return values, center, vs, origin, 6.2


def test_sdf_sphere_largest_radius(uos, sdf_sphere):
    values, center, vs, origin, radius = sdf_sphere
    r = uos.convert_dense(values, voxel_size=vs, origin=origin, keep_boundary_points=True)
    assert r.voxel_size == vs
    assert abs(r.radii.max() - radius) <= vs
    # The biggest sphere sits at the sphere's centre, in world space (origin honoured).
    assert np.linalg.norm(r.centers[np.argmax(r.radii)] - center) <= vs
    # Every sphere centre inside the ball, every boundary point on its surface.
    assert np.all(np.linalg.norm(r.centers - center, axis=1) <= radius + vs)
    d = np.linalg.norm(r.boundary_points - center, axis=1) - radius
    assert np.abs(d).max() <= vs
    assert 1.5 <= len(r.radii) / r.boundary_point_count <= 4.5


def test_fog_inside_above(uos, sdf_sphere):
    values, center, vs, origin, radius = sdf_sphere
    fog = (values < 0).astype(np.float32)  # 1 inside, 0 outside
    r = uos.convert_dense(fog, voxel_size=vs, origin=origin, threshold=0.5, inside="above")
    assert len(r.radii) > 100
    assert abs(r.radii.max() - radius) <= vs
    assert np.linalg.norm(r.centers[np.argmax(r.radii)] - center) <= vs
    assert np.all(np.linalg.norm(r.centers - center, axis=1) <= radius + vs)


def test_fog_inside_below_is_the_complement(uos, sdf_sphere):
    # A fog read with the wrong rule: "inside" is then the shell between the ball and the
    # array edge, so spheres no longer sit at the centre.
    values, center, vs, origin, radius = sdf_sphere
    fog = (values < 0).astype(np.float32)
    r = uos.convert_dense(fog, voxel_size=vs, origin=origin, threshold=0.5, inside="below")
    assert np.all(np.linalg.norm(r.centers - center, axis=1) >= radius - 2 * vs)


def test_dense_accepts_float64_and_converts(uos, sdf_sphere):
    values, center, vs, origin, radius = sdf_sphere
    a = uos.convert_dense(values, voxel_size=vs, origin=origin)
    b = uos.convert_dense(values.astype(np.float64), voxel_size=vs, origin=origin)
    np.testing.assert_array_equal(a.radii, b.radii)


@pytest.mark.parametrize(
    "kwargs, values, words",
    [
        (dict(inside="sideways"), None, ["inside", "sideways"]),
        (dict(voxel_size=-1.0), None, ["voxel size"]),
        ({}, np.zeros((4, 4), np.float32), ["(nx, ny, nz)"]),
        ({}, np.zeros((1, 4, 4), np.float32), ["at least 2"]),
        ({}, "nan", ["NaN"]),
        ({}, "outside", ["cross the threshold"]),
    ],
)
def test_dense_errors(uos, sdf_sphere, kwargs, values, words):
    if values is None:
        values = sdf_sphere[0]
    elif isinstance(values, str) and values == "nan":
        values = sdf_sphere[0].copy()
        values[3, 4, 5] = np.nan
    elif isinstance(values, str) and values == "outside":
        values = np.full((8, 8, 8), 5.0, np.float32)
    with pytest.raises(uos.UosError) as e:
        uos.convert_dense(values, **kwargs)
    for w in words:
        assert w in str(e.value), str(e.value)
