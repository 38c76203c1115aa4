"""Matching through the `uos` module (thesis ch. 6): sphere features, parts, the optimal
matching, registration, shape distances and morphs."""
import math

import numpy as np
import pytest


# ---- helpers ------------------------------------------------------------------------------

def rotation(axis, angle):
    """The rotation matrix about `axis` by `angle` radians (Rodrigues)."""
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def rotate_rows(v, axis, angle):
    """Each row of `v` rotated about the matching row of `axis` by the matching `angle` (Rodrigues)."""
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return v * c + np.cross(axis, v) * s + axis * (axis * v).sum(axis=-1, keepdims=True) * (1 - c)


def quaternion_matrix(q):
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def similarity(scale, rot, shift):
    t = np.eye(4)
    t[:3, :3] = scale * rot
    t[:3, 3] = shift
    return t


def transformed(model, t):
    """Centres mapped by the 4x4 `t`, radii scaled by |det L|^(1/3)."""
    c, r = model
    return c @ t[:3, :3].T + t[:3, 3], r * abs(np.linalg.det(t[:3, :3])) ** (1 / 3)


def rows(centers, radii):
    return set(map(tuple, np.c_[centers, radii].tolist()))


R_TEST = rotation([1, 2, 3], 0.7)
T_TEST = similarity(1.7, R_TEST, [0.3, -2.0, 5.0])


# ---- fixtures -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def models(uos, cgal_meshes):
    """Budget fits of the hand (60 and 120 spheres) and the knot (60), converted at resolution 48."""
    out = {}
    for name, mesh, counts in (("hand", "hand.off", (60, 120)), ("knot", "knot1.off", (60,))):
        v, t = uos.read_mesh(str(cgal_meshes / mesh))
        dense = uos.convert_mesh(v, t, resolution=48)
        for n in counts:
            s = uos.fit_spheres(dense.centers, dense.radii, v, t, n)
            assert len(s.radii) == n
            out[f"{name}{n}"] = (np.array(s.centers), np.array(s.radii))
    return out


@pytest.fixture(scope="module")
def hand(models):
    return models["hand120"]


@pytest.fixture(scope="module")
def knot(models):
    return models["knot60"]


# ---- match_spheres ------------------------------------------------------------------------

@pytest.mark.parametrize("a_name,b_name", [("hand120", "knot60"), ("knot60", "hand120"), ("hand60", "knot60")])
def test_pairs_cover_both_models(uos, models, a_name, b_name):
    a, b = models[a_name], models[b_name]
    n, k = len(a[1]), len(b[1])
    m = uos.match_spheres(*a, *b)
    p = max(n, k)
    assert m.pairs.shape == (p, 2) and m.pairs.dtype == np.int64
    assert len(m) == p
    assert m.pairs[:, 0].min() >= 0 and m.pairs[:, 0].max() < n
    assert m.pairs[:, 1].min() >= 0 and m.pairs[:, 1].max() < k
    count_a = np.bincount(m.pairs[:, 0], minlength=n)
    count_b = np.bincount(m.pairs[:, 1], minlength=k)
    larger, smaller = (count_a, count_b) if n >= k else (count_b, count_a)
    assert (larger == 1).all()
    assert (smaller >= 1).all()
    assert m.optimal_pairs == min(n, k)
    # the optimal part is a matching: every sphere of the smaller model exactly once
    small_side = 1 if n >= k else 0
    assert sorted(m.pairs[:m.optimal_pairs, small_side].tolist()) == list(range(min(n, k)))
    assert m.cost.shape == (p,)
    assert (m.cost >= 0).all() and (m.cost <= 3).all()
    assert m.shape_distance == pytest.approx(m.cost.mean(), rel=1e-12)
    assert m.optimal_cost == pytest.approx(m.cost[:m.optimal_pairs].sum(), rel=1e-12)
    assert m.rotations.shape == (p, 4)
    assert np.abs(np.linalg.norm(m.rotations, axis=1) - 1).max() < 1e-12
    assert m.alignment.shape == (4, 4)
    # (the corner comes out 1 - 1.1e-16 when A is the larger model: close, not exact)
    assert np.abs(m.alignment[3] - [0, 0, 0, 1]).max() < 1e-12
    assert m.iterations == 0


def test_left_overs_take_the_partner_of_their_nearest_matched_sphere(uos, models):
    a, b = models["knot60"], models["hand120"]  # A smaller
    m = uos.match_spheres(*a, *b)
    partner = -np.ones(len(b[1]), dtype=np.int64)
    partner[m.pairs[:m.optimal_pairs, 1]] = m.pairs[:m.optimal_pairs, 0]
    matched = np.flatnonzero(partner >= 0)
    assert len(matched) == m.optimal_pairs
    for i, j in m.pairs[m.optimal_pairs:]:
        d = ((b[0][matched] - b[0][j]) ** 2).sum(axis=1)
        assert i == partner[matched[d.argmin()]]


def test_matching_is_symmetric(uos, models):
    a, b = models["hand60"], models["hand120"]
    ab, ba = uos.match_spheres(*a, *b), uos.match_spheres(*b, *a)
    assert sorted(map(tuple, ab.pairs.tolist())) == sorted(map(tuple, ba.pairs[:, ::-1].tolist()))
    assert ab.shape_distance == pytest.approx(ba.shape_distance, rel=1e-9)
    assert ab.optimal_cost == pytest.approx(ba.optimal_cost, rel=1e-9)


def test_exact_similarity_copy_matches_itself(uos, hand):
    b = transformed(hand, T_TEST)
    m = uos.match_spheres(*hand, *b)
    assert m.shape_distance < 1e-9
    assert np.array_equal(m.pairs, np.c_[np.arange(len(hand[1])), np.arange(len(hand[1]))])
    assert np.abs(m.alignment - T_TEST).max() < 1e-8
    # every pair's local rotation is the applied one
    assert max(np.abs(quaternion_matrix(q) - R_TEST).max() for q in m.rotations) < 1e-8
    # with B's spheres shuffled the pairs follow the shuffle
    perm = np.random.default_rng(3).permutation(len(hand[1]))
    m = uos.match_spheres(*hand, b[0][perm], b[1][perm])
    assert m.shape_distance < 1e-9
    assert np.array_equal(perm[m.pairs[:, 1]], m.pairs[:, 0])


def test_keep_alignment_keeps_the_orientation(uos, hand):
    b = transformed(hand, T_TEST)
    moments = uos.match_spheres(*hand, *b, alignment="moments")
    keep = uos.match_spheres(*hand, *b, alignment="keep")
    # "keep" scales and translates only; "moments" finds the rotation
    assert np.abs(keep.alignment[:3, :3] - 1.7 * np.eye(3)).max() < 1e-9
    assert np.abs(moments.alignment[:3, :3] - 1.7 * R_TEST).max() < 1e-8
    assert moments.shape_distance < 1e-9 < 1e-4 < keep.shape_distance
    # led by position alone, the unrotated frame pairs most spheres wrongly
    moments_p = uos.match_spheres(*hand, *b, alignment="moments", weights=(1, 0, 0))
    keep_p = uos.match_spheres(*hand, *b, alignment="keep", weights=(1, 0, 0))
    identity = np.arange(len(hand[1]))
    assert np.array_equal(moments_p.pairs, np.c_[identity, identity])
    assert (keep_p.pairs[:, 0] == keep_p.pairs[:, 1]).mean() < 0.5
    # without a rotation "keep" finds the copy too
    shifted = transformed(hand, similarity(0.5, np.eye(3), [1.0, 2.0, 3.0]))
    m = uos.match_spheres(*hand, *shifted, alignment="keep")
    assert m.shape_distance < 1e-9
    assert np.abs(m.alignment - similarity(0.5, np.eye(3), [1.0, 2.0, 3.0])).max() < 1e-9


def test_iterations_stop_when_the_matching_settles(uos, models):
    a, b = models["hand60"], models["hand120"]
    m0 = uos.match_spheres(*a, *b)
    m5 = uos.match_spheres(*a, *b, iterations=5)
    assert 1 <= m5.iterations < 5
    assert m5.shape_distance <= m0.shape_distance + 1e-12
    copy = uos.match_spheres(*b, *transformed(b, T_TEST), iterations=5)
    assert copy.iterations < 5 and copy.shape_distance < 1e-9


def test_segmentation_only_adds_cost(uos, models):
    a, b = models["hand60"], models["hand120"]
    plain = uos.match_spheres(*a, *b)
    parts = uos.match_spheres(*a, *b, segmentation=True)
    assert parts.pairs.shape == plain.pairs.shape
    assert parts.optimal_pairs == plain.optimal_pairs
    assert (np.bincount(parts.pairs[:, 1], minlength=len(b[1])) == 1).all()
    assert (np.bincount(parts.pairs[:, 0], minlength=len(a[1])) >= 1).all()
    # a pair across unmatched parts costs more, never less
    assert parts.optimal_cost >= plain.optimal_cost - 1e-9
    # an exact copy has matching parts: still distance 0, identity pairs
    copy = uos.match_spheres(*b, *transformed(b, T_TEST), segmentation=True)
    assert copy.shape_distance < 1e-9
    assert np.array_equal(copy.pairs[:, 0], copy.pairs[:, 1])


def _bad_match_inputs(a, b):
    (ac, ar), (bc, br) = a, b
    empty = (np.zeros((0, 3)), np.zeros(0))
    nan_c = ac.copy()
    nan_c[0, 0] = np.nan
    return [
        ((ac[:, :2], ar, bc, br), {}, r"centers must be an \(N, 3\) array"),
        ((ac, ar[:-1], bc, br), {}, r"radii must be a \(N,\) array matching centers"),
        ((ac, ar, bc.ravel(), br), {}, r"centers must be an \(N, 3\) array"),
        ((ac, -ar, bc, br), {}, r"radius .* must be positive"),
        ((nan_c, ar, bc, br), {}, r"NaN or infinite centre"),
        ((ac, ar, bc, br), {"weights": (1.5, 0, 0)}, r"weights must be in \[0, 1\]"),
        ((ac, ar, bc, br), {"weights": (-0.1, 1, 0)}, r"weights must be in \[0, 1\]"),
        ((ac, ar, bc, br), {"weights": (math.nan, 1, 0)}, r"weights must be in \[0, 1\]"),
        ((ac, ar, bc, br), {"weights": (0, 0, 0)}, r"at least one weight must be above 0"),
        ((ac, ar, bc, br), {"alignment": "principal"}, r"alignment must be 'moments' or 'keep', got 'principal'"),
        ((ac, ar, bc, br), {"iterations": -1}, r"iterations must be >= 0"),
        ((*empty, bc, br), {}, r"no spheres"),
        ((ac, ar, *empty), {}, r"no spheres"),
    ]


def test_match_spheres_rejects_bad_input(uos, models):
    for args, kwargs, message in _bad_match_inputs(models["hand60"], models["knot60"]):
        with pytest.raises(uos.UosError, match=message):
            uos.match_spheres(*args, **kwargs)
        # shape_distance validates the same way
        with pytest.raises(uos.UosError, match=message):
            uos.shape_distance(*args, **kwargs)


# ---- sphere_features / feature_distance ---------------------------------------------------

MISSING_ARM = 1 + math.sin(math.atan(-1))


def test_features_shapes_and_arms(uos, hand):
    arms, lengths, present = uos.sphere_features(*hand)
    n = len(hand[1])
    assert arms.shape == (n, 4, 3) and lengths.shape == (n, 4) and present.shape == (n,)
    assert present.dtype == np.int64
    assert present.min() >= 0 and present.max() <= 4
    real = np.arange(4)[None, :] < present[:, None]
    assert np.abs(np.linalg.norm(arms, axis=2)[real] - lengths[real]).max() < 1e-12
    assert (lengths[real] > 0).all() and (lengths[real] < 2).all()
    assert (arms[~real] == 0).all()
    assert np.all(np.abs(lengths[~real] - MISSING_ARM) < 1e-15)  # (the two-sphere test has missing arms)


def test_feature_arms_point_at_the_largest_neighbours(uos):
    centers = np.array([[0, 0, 0], [2, 0, 0], [0, 3, 0], [0, 0, 1.5], [-1, -1, -1]], dtype=float)
    radii = np.array([1.0, 0.5, 0.7, 0.6, 0.4])
    arms, lengths, present = uos.sphere_features(centers, radii)
    assert present[0] == 4
    # sorted by decreasing neighbour radius: spheres 2, 3, 1, 4
    for k, j in enumerate((2, 3, 1, 4)):
        d = centers[j] - centers[0]
        g = (radii[j] - radii[0]) / np.linalg.norm(d)
        m = 1 + math.sin(math.atan(g))
        assert lengths[0, k] == pytest.approx(m, rel=1e-12)
        assert np.abs(arms[0, k] - m * d / np.linalg.norm(d)).max() < 1e-12
    # two spheres: one arm each, the others missing
    arms, lengths, present = uos.sphere_features(centers[:2], radii[:2])
    assert present.tolist() == [1, 1]
    assert lengths[0, 0] == pytest.approx(1 + math.sin(math.atan(-0.25)))
    assert lengths[1, 0] == pytest.approx(1 + math.sin(math.atan(0.25)))
    assert np.abs(arms[0, 0] - [lengths[0, 0], 0, 0]).max() < 1e-12
    assert np.abs(arms[1, 0] + [lengths[1, 0], 0, 0]).max() < 1e-12
    assert np.abs(lengths[:, 1:] - MISSING_ARM).max() < 1e-15


def test_features_follow_a_similarity(uos, hand):
    arms, lengths, present = uos.sphere_features(*hand)
    arms_b, lengths_b, present_b = uos.sphere_features(*transformed(hand, T_TEST))
    assert np.array_equal(present, present_b)
    assert np.abs(lengths - lengths_b).max() < 1e-9
    assert np.abs(arms @ R_TEST.T - arms_b).max() < 1e-9


ARMS = np.array([[1.0, 0, 0], [0, 1.2, 0], [0, 0, 0.8], [-0.5, -0.5, 0.2]])


@pytest.mark.parametrize("present", [4, 3, 2])
def test_feature_distance_of_a_rotated_feature(uos, present):
    arms = ARMS.copy()
    arms[present:] = 0
    lengths = np.linalg.norm(ARMS, axis=1)
    lengths[present:] = MISSING_ARM
    rot = rotation([0.2, -1, 0.5], 1.1)
    d, r = uos.feature_distance(arms, lengths, present, arms @ rot.T, lengths, present)
    assert d < 1e-12
    assert r.shape == (3, 3)
    # the tie-break towards the identity perturbs the rotation by ~1e-9
    assert np.abs(r - rot).max() < 1e-7
    # the arms' order does not matter (the distance minimises over pairings)
    perm = {2: [1, 0, 2, 3], 3: [2, 0, 1, 3], 4: [2, 0, 3, 1]}[present]  # real arms stay first
    d, r = uos.feature_distance(arms, lengths, present, (arms @ rot.T)[perm], lengths[perm], present)
    assert d < 1e-12 and np.abs(r - rot).max() < 1e-7


def test_feature_distance_is_symmetric_and_bounded(uos, hand):
    arms, lengths, present = uos.sphere_features(*hand)
    rng = np.random.default_rng(1)
    for i, j in rng.integers(len(present), size=(20, 2)):
        fa = (arms[i], lengths[i], int(present[i]))
        fb = (arms[j], lengths[j], int(present[j]))
        dab, rab = uos.feature_distance(*fa, *fb)
        dba, rba = uos.feature_distance(*fb, *fa)
        assert dab == pytest.approx(dba, rel=1e-9, abs=1e-12)
        assert np.abs(rab.T - rba).max() < 1e-7
        assert np.abs(rab @ rab.T - np.eye(3)).max() < 1e-12 and np.linalg.det(rab) == pytest.approx(1)
        # at least the rotation-free bound (sorted lengths paired), at most 16
        bound = ((np.sort(lengths[i]) - np.sort(lengths[j])) ** 2).sum()
        assert bound - 1e-9 <= dab <= 16
        # and the energy of the returned rotation under its best pairing
        assert _energy(rab, *fa, *fb) == pytest.approx(dab, rel=1e-6, abs=1e-9)


def _energy(rot, arms_a, lengths_a, present_a, arms_b, lengths_b, present_b):
    """Minimum spring energy over arm pairings at the fixed rotation `rot`."""
    from itertools import permutations
    best = math.inf
    for p in permutations(range(4)):
        e = 0.0
        for k, l in enumerate(p):
            if k < present_a and l < present_b:
                e += ((rot @ arms_a[k] - arms_b[l]) ** 2).sum()
            else:
                e += (lengths_a[k] - lengths_b[l]) ** 2
        best = min(best, e)
    return best


def test_features_without_arms(uos):
    lengths_a = np.array([MISSING_ARM] * 4)
    lengths_b = np.array([0.5, 1.5, MISSING_ARM, MISSING_ARM])
    zero = np.zeros((4, 3))
    d, r = uos.feature_distance(zero, lengths_a, 0, zero, lengths_a, 0)
    assert d == 0 and np.abs(r - np.eye(3)).max() < 1e-12
    d, _ = uos.feature_distance(zero, lengths_a, 0, zero, lengths_b, 0)
    assert d == pytest.approx(((np.sort(lengths_a) - np.sort(lengths_b)) ** 2).sum())


def test_feature_distance_rejects_bad_features(uos):
    lengths = np.linalg.norm(ARMS, axis=1)
    with pytest.raises(uos.UosError, match=r"feature a: arms must be \(4, 3\) and lengths \(4,\)"):
        uos.feature_distance(ARMS[:3], lengths, 4, ARMS, lengths, 4)
    with pytest.raises(uos.UosError, match=r"feature b: arms must be \(4, 3\) and lengths \(4,\)"):
        uos.feature_distance(ARMS, lengths, 4, ARMS, lengths[:3], 4)
    with pytest.raises(uos.UosError, match=r"feature a: present must be in \[0, 4\]"):
        uos.feature_distance(ARMS, lengths, 5, ARMS, lengths, 4)
    with pytest.raises(uos.UosError, match=r"feature b: present must be in \[0, 4\]"):
        uos.feature_distance(ARMS, lengths, 4, ARMS, lengths, -1)


def test_feature_distance_of_a_feature_with_itself_is_zero_for_near_parallel_arms(uos):
    d = np.array([[1, 0, 0], [1, 0.01, 0], [1, 0, 0.01], [1, -0.01, -0.005]])
    lengths = np.array([1.0, 0.9, 0.8, 0.7])
    arms = d / np.linalg.norm(d, axis=1)[:, None] * lengths[:, None]
    dist, _ = uos.feature_distance(arms, lengths, 4, arms, lengths, 4)
    assert dist < 1e-9


# ---- segment_spheres ----------------------------------------------------------------------

def test_segment_labels(uos, hand):
    labels = uos.segment_spheres(*hand)
    n = len(hand[1])
    assert labels.shape == (n,) and labels.dtype == np.int64
    count = labels.max() + 1
    assert labels.min() == 0
    sizes = np.bincount(labels)
    assert len(sizes) == count and (sizes > 0).all()  # labels [0, count) all used
    assert count >= 2  # a hand has fingers
    assert sizes.min() >= 3  # the default min_part_size
    # numbered by each part's lowest sphere
    first = np.unique(labels, return_index=True)[1]
    assert (np.diff(first) > 0).all()
    # deterministic, and the same for a similar copy
    assert np.array_equal(labels, uos.segment_spheres(*hand))
    assert np.array_equal(labels, uos.segment_spheres(*transformed(hand, T_TEST)))
    fine = uos.segment_spheres(*hand, skinny_angle=120, min_part_size=1)
    assert fine.shape == (n,) and 0 <= fine.min() and fine.max() < n


def test_parts_never_span_separate_pieces(uos, hand):
    c, r = hand
    labels = uos.segment_spheres(np.vstack([c, c + [100.0, 0, 0]]), np.r_[r, r])
    assert not set(labels[:len(r)].tolist()) & set(labels[len(r):].tolist())


def test_segment_rejects_bad_options(uos, hand):
    with pytest.raises(uos.UosError, match="min_part_size must be >= 0"):
        uos.segment_spheres(*hand, min_part_size=-1)
    for angle in (90.0, 180.0, -5.0, 200.0, math.nan):
        with pytest.raises(uos.UosError, match=r"skinny angle .* outside \(90, 180\)"):
            uos.segment_spheres(*hand, skinny_angle=angle)
    with pytest.raises(uos.UosError, match=r"centers must be an \(N, 3\) array"):
        uos.segment_spheres(hand[0][:, :2], hand[1])


# ---- register_spheres ---------------------------------------------------------------------

@pytest.mark.parametrize("name", ["hand120", "knot60"])
@pytest.mark.parametrize("kind", ["similarity", "affine"])
def test_register_an_exact_similarity_copy(uos, models, name, kind):
    a = models[name]
    g = uos.register_spheres(*a, *transformed(a, T_TEST), kind=kind)
    assert np.abs(g.matrix - T_TEST).max() < 1e-6
    assert g.converged and g.rms < 1e-6
    assert 1 <= g.iterations <= 20
    assert g.match.pairs.shape == (len(a[1]), 2)
    assert g.shape_distance == g.match.shape_distance and g.shape_distance < 1e-9


def test_register_an_exact_rigid_copy(uos, hand):
    t = similarity(1.0, rotation([0, 0, 1], 0.4), [0.1, 0.2, 0.3])
    g = uos.register_spheres(*hand, *transformed(hand, t), kind="rigid")
    assert np.abs(g.matrix - t).max() < 1e-6 and g.rms < 1e-6


def test_rigid_never_scales(uos, hand):
    g = uos.register_spheres(*hand, *transformed(hand, T_TEST), kind="rigid")
    lin = g.matrix[:3, :3]
    assert np.abs(lin @ lin.T - np.eye(3)).max() < 1e-9 and np.linalg.det(lin) == pytest.approx(1)


THESIS_AFFINE = np.array([[0.9659, -0.2588, 0.0, -5 / 64], [0.2578, 0.9623, 0.0872, 5.6 / 64],
                          [-0.0226, -0.0842, 0.9962, 0.2 / 64], [0, 0, 0, 1]])


def sheared(e):
    t = np.eye(4)
    t[:3, :3] = np.diag([1 + e, 1, 1 - e])
    t[0, 1] = e
    t[:3, 3] = [1.0, 2.0, -3.0]
    return t


@pytest.mark.parametrize("t", [THESIS_AFFINE, sheared(0.1)], ids=["thesis", "shear0.1"])
def test_register_an_exact_affine_copy(uos, hand, t):
    g = uos.register_spheres(*hand, *transformed(hand, t), kind="affine")
    assert np.abs(g.matrix - t).max() < 1e-6
    assert g.converged and g.rms < 1e-6


def test_register_an_affine_copy_of_the_knot_from_its_own_frame(uos, knot):
    g = uos.register_spheres(*knot, *transformed(knot, sheared(0.05)), kind="affine", alignment="keep")
    assert np.abs(g.matrix - sheared(0.05)).max() < 1e-6


def test_register_an_affine_copy_of_the_knot_from_the_moments(uos, knot):
    # The knot's two largest principal moments are nearly equal: the moments start also
    # tries turns about the third axis, or it would settle about 1.9 off per entry.
    g = uos.register_spheres(*knot, *transformed(knot, sheared(0.05)), kind="affine")
    assert np.abs(g.matrix - sheared(0.05)).max() < 1e-6


def test_register_rejects_bad_options(uos, models):
    a, b = models["hand60"], models["hand120"]
    for kind in ("rigid", "similarity", "affine"):
        assert uos.register_spheres(*a, *b, kind=kind).matrix.shape == (4, 4)
    for kind in ("Rigid", "projective", ""):
        with pytest.raises(uos.UosError, match=r"kind must be 'rigid', 'similarity' or 'affine'"):
            uos.register_spheres(*a, *b, kind=kind)
    assert uos.register_spheres(*a, *b, trim=1.0).matrix.shape == (4, 4)
    for trim in (0.0, -0.5, 1.0001, math.nan):
        with pytest.raises(uos.UosError, match=r"trim must be in \(0, 1\]"):
            uos.register_spheres(*a, *b, trim=trim)
    with pytest.raises(uos.UosError, match="max_iterations must be >= 0"):
        uos.register_spheres(*a, *b, max_iterations=-1)
    with pytest.raises(uos.UosError, match="alignment must be"):
        uos.register_spheres(*a, *b, alignment="none")
    with pytest.raises(uos.UosError, match="at least one weight"):
        uos.register_spheres(*a, *b, weights=(0, 0, 0))


# ---- shape_distance / distance_matrix -----------------------------------------------------

@pytest.fixture(scope="module")
def four(models):
    """Four models: two hands, the knot, and a similar copy of the second hand."""
    return [models["hand60"], models["hand120"], models["knot60"],
            transformed(models["hand120"], T_TEST)]


def test_shape_distance_is_the_matchings(uos, models):
    a, b = models["hand60"], models["knot60"]
    for kw in ({}, {"weights": (1, 0, 0), "alignment": "keep"}, {"iterations": 2}, {"segmentation": True}):
        d = uos.shape_distance(*a, *b, **kw)
        assert d == pytest.approx(uos.match_spheres(*a, *b, **kw).shape_distance, rel=1e-12, abs=1e-15)
        assert 0 < d <= 3


@pytest.mark.parametrize("kw", [{}, {"weights": (1, 0, 0), "alignment": "keep"}])
def test_distance_matrix_is_the_pairwise_distances(uos, four, kw):
    d = uos.distance_matrix(four, **kw)
    assert d.shape == (4, 4) and d.dtype == np.float64
    assert np.array_equal(d, d.T)
    assert np.array_equal(np.diag(d), np.zeros(4))
    for i in range(4):
        for j in range(4):
            if i != j:
                assert d[i, j] == pytest.approx(uos.shape_distance(*four[i], *four[j], **kw), rel=1e-9, abs=1e-12)
    # model 3 is a rotated, scaled copy of model 1: the same shape under the moments alignment
    if kw:
        assert d[1, 3] > 1e-4
    else:
        assert d[1, 3] < 1e-9
    assert all(d[i, j] > 1e-4 for i, j in ((0, 1), (0, 2), (0, 3), (1, 2), (2, 3)))


def test_distance_matrix_of_few_models(uos, four):
    assert uos.distance_matrix([]).shape == (0, 0)
    assert np.array_equal(uos.distance_matrix(four[:1]), [[0.0]])


def test_distance_matrix_progress_and_cancel(uos, four):
    calls = []
    d = uos.distance_matrix(four, progress=lambda stage, f: calls.append((stage, f)))
    assert calls and {s for s, _ in calls} == {"distance matrix"}
    fractions = [f for _, f in calls]
    assert fractions == sorted(fractions) and fractions[0] == 0 and fractions[-1] == 1
    assert np.array_equal(d, uos.distance_matrix(four))
    with pytest.raises(uos.Cancelled):
        uos.distance_matrix(four, progress=lambda stage, f: False)
    assert issubclass(uos.Cancelled, uos.UosError)

    def boom(stage, f):
        raise ValueError("boom")

    with pytest.raises(ValueError, match="boom"):
        uos.distance_matrix(four, progress=boom)


def test_distance_matrix_names_the_bad_model(uos, four):
    with pytest.raises(uos.UosError, match=r"model 1: .*no spheres"):
        uos.distance_matrix([four[0], (np.zeros((0, 3)), np.zeros(0))])
    with pytest.raises(uos.UosError, match=r"model 2: centers must be an \(N, 3\) array"):
        uos.distance_matrix([four[0], four[1], (np.zeros((3, 2)), np.ones(3))])
    with pytest.raises(uos.UosError, match="alignment must be"):
        uos.distance_matrix(four, alignment="bogus")


# ---- build_morph --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def chain(models):
    return [models["hand60"], models["hand120"], models["knot60"]]


def test_morph_arrays(uos, chain):
    mo = uos.build_morph(chain)
    t = len(mo)
    assert t >= max(len(r) for _, r in chain)
    assert mo.key_centers.shape == (3, t, 3) and mo.key_radii.shape == (3, t)
    assert mo.path_center.shape == (2, t, 3) and mo.path_axis.shape == (2, t, 3)
    assert mo.path_angle.shape == (2, t) and mo.path_pitch.shape == (2, t)
    assert mo.shape_distance.shape == (2,)
    for s in range(2):
        assert mo.shape_distance[s] == pytest.approx(uos.shape_distance(*chain[s], *chain[s + 1]), rel=1e-12)
    # each key is exactly its model's spheres (rows repeated where a sphere has several partners)
    for k, (c, r) in enumerate(chain):
        assert rows(mo.key_centers[k], mo.key_radii[k]) == rows(c, r)


def test_morph_interpolates_through_the_keys(uos, chain):
    mo = uos.build_morph(chain)
    for factor, key in ((0.0, 0), (0.5, 1), (1.0, 2), (-0.5, 0), (1.5, 2)):
        c, r = mo.interpolate(factor)
        assert np.array_equal(c, mo.key_centers[key]) and np.array_equal(r, mo.key_radii[key]), factor
    with pytest.raises(uos.UosError, match="finite"):
        mo.interpolate(math.nan)


def test_straight_morph_is_the_linear_mix(uos, models):
    a, b = models["hand120"], models["knot60"]
    mo = uos.build_morph([a, b])
    m = uos.match_spheres(*a, *b)
    assert len(mo) == len(m)
    # the tracks are the matched pairs
    tracks = sorted(map(tuple, np.c_[mo.key_centers[0], mo.key_radii[0], mo.key_centers[1], mo.key_radii[1]].tolist()))
    pairs = sorted(map(tuple, np.c_[a[0][m.pairs[:, 0]], a[1][m.pairs[:, 0]], b[0][m.pairs[:, 1]], b[1][m.pairs[:, 1]]].tolist()))
    assert tracks == pairs
    for factor in (0.25, 0.6):
        c, r = mo.interpolate(factor)
        assert np.abs(c - ((1 - factor) * mo.key_centers[0] + factor * mo.key_centers[1])).max() < 1e-12
        assert np.abs(r - ((1 - factor) * mo.key_radii[0] + factor * mo.key_radii[1])).max() < 1e-12
    move = mo.key_centers[1] - mo.key_centers[0]
    assert (mo.path_angle == 0).all()
    assert np.abs(mo.path_pitch[0] - np.linalg.norm(move, axis=1)).max() < 1e-12
    assert np.abs(np.linalg.norm(mo.path_axis, axis=2) - 1).max() < 1e-12


def test_arc_morph_follows_the_screw_formula(uos, models):
    a, b = models["hand120"], models["knot60"]
    mo = uos.build_morph([a, b], path="arc")
    frm, to = mo.key_centers[0], mo.key_centers[1]
    center, axis, angle, pitch = mo.path_center[0], mo.path_axis[0], mo.path_angle[0], mo.path_pitch[0]
    assert np.abs(np.linalg.norm(axis, axis=1) - 1).max() < 1e-12
    assert (angle >= 0).all() and (angle <= math.pi + 1e-12).all() and angle.max() > 0.1
    for t in (0.25, 0.5, 0.8, 1.0):
        p = center + rotate_rows(frm - center, axis, t * angle) + t * pitch[:, None] * axis
        c, r = mo.interpolate(t)
        assert np.abs(p - c).max() < 1e-9, t
        assert np.abs(r - ((1 - t) * mo.key_radii[0] + t * mo.key_radii[1])).max() < 1e-12
    # the path ends where it should, and turns by the matched rotation
    p1 = center + rotate_rows(frm - center, axis, angle) + pitch[:, None] * axis
    assert np.abs(p1 - to).max() < 1e-9
    m = uos.match_spheres(*a, *b)
    q = m.rotations
    matched_angle = 2 * np.arctan2(np.linalg.norm(q[:, 1:], axis=1), np.abs(q[:, 0]))
    assert np.abs(np.sort(matched_angle) - np.sort(angle)).max() < 1e-9


def test_morph_rejects_bad_input(uos, chain):
    with pytest.raises(uos.UosError, match="path must be 'straight' or 'arc', got 'bogus'"):
        uos.build_morph(chain, path="bogus")
    for few in ([], chain[:1]):
        with pytest.raises(uos.UosError, match=rf"at least two models \(got {len(few)}\)"):
            uos.build_morph(few)
    with pytest.raises(uos.UosError, match=r"model 1: .*no spheres"):
        uos.build_morph([chain[0], (np.zeros((0, 3)), np.zeros(0))])
    with pytest.raises(uos.UosError, match="weights must be in"):
        uos.build_morph(chain, weights=(2, 0, 0))


def test_morph_progress_and_cancel(uos, chain):
    calls = []
    uos.build_morph(chain, progress=lambda stage, f: calls.append((stage, f)))
    assert calls and {s for s, _ in calls} == {"morph"}
    fractions = [f for _, f in calls]
    assert fractions == sorted(fractions) and fractions[0] == 0 and fractions[-1] == 1
    with pytest.raises(uos.Cancelled):
        uos.build_morph(chain, progress=lambda stage, f: False)
