// Morphs through two or more models (thesis 6.4.4): tracks reproduce every key exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

#include "test_support.h"
#include "uos/core/error.h"
#include "uos/match/morph.h"

using namespace uos;
using namespace uos::test;

namespace {

using Sphere = std::tuple<double, double, double, double>;

std::set<Sphere> as_set(const SphereSet& s) {
    std::set<Sphere> out;
    for (Eigen::Index i = 0; i < Eigen::Index(s.size()); ++i)
        out.emplace(s.centers(i, 0), s.centers(i, 1), s.centers(i, 2), s.radii[i]);
    return out;
}

const std::vector<SphereSet>& models() {
    static const std::vector<SphereSet> m = {fitted_spheres(hand_mesh(), 48, 90),
                                             fitted_spheres(read_mesh(cgal_mesh("knot1.off")), 48, 140),
                                             fitted_spheres(read_mesh(cgal_mesh("bunny00.off")), 48, 60)};
    return m;
}

}  // namespace

TEST(Morph, EveryKeyIsItsModelAndTheEndsAreExact) {
    for (const MorphPathKind path : {MorphPathKind::Straight, MorphPathKind::Arc}) {
        MorphOptions o;
        o.path = path;
        const Morph m = build_morph(models(), o);
        ASSERT_EQ(m.keys.size(), 3u);
        ASSERT_EQ(m.segments(), 2u);
        EXPECT_GE(m.tracks(), 140u);
        for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(as_set(m.keys[k]), as_set(models()[k])) << "key " << k;
        // factor 0, 1/2 and 1 give the keys exactly.
        for (const auto& [f, k] : {std::pair{0.0, 0}, std::pair{0.5, 1}, std::pair{1.0, 2}}) {
            const SphereSet s = interpolate_morph(m, f);
            EXPECT_EQ(s.centers, m.keys[std::size_t(k)].centers);
            EXPECT_EQ(s.radii, m.keys[std::size_t(k)].radii);
        }
        // Paths end where the next key starts; radii change linearly.
        for (std::size_t s = 0; s < 2; ++s)
            for (std::size_t j = 0; j < m.tracks(); ++j) {
                const Vec3 from = m.keys[s].centers.row(Eigen::Index(j)).transpose();
                const Vec3 to = m.keys[s + 1].centers.row(Eigen::Index(j)).transpose();
                EXPECT_LT((point_on_path(m.paths[s][j], from, 1.0) - to).norm(), 1e-9);
            }
        const SphereSet quarter = interpolate_morph(m, 0.25);
        EXPECT_LT((quarter.radii - 0.5 * (m.keys[0].radii + m.keys[1].radii)).cwiseAbs().maxCoeff(), 1e-12);
        if (path == MorphPathKind::Straight)
            EXPECT_LT((quarter.centers - 0.5 * (m.keys[0].centers + m.keys[1].centers)).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_EQ(m.shape_distance.size(), 2u);
        EXPECT_GT(m.shape_distance[0], 0.0);
    }
}

/// @p n spheres along a helix: a small model for the argument checks (fits cost seconds).
static SphereSet helix(std::size_t n, double turn) {
    SphereSet s;
    s.centers.resize(Eigen::Index(n), 3);
    s.radii.resize(Eigen::Index(n));
    for (std::size_t i = 0; i < n; ++i) {
        const double t = turn * double(i);
        s.centers.row(Eigen::Index(i)) << std::cos(t), std::sin(t), 0.1 * t;
        s.radii[Eigen::Index(i)] = 0.2 + 0.01 * double(i % 5);
    }
    return s;
}

TEST(Morph, RejectsTooFewModels) {
    const SphereSet a = helix(12, 0.5), b = helix(9, 0.8);
    EXPECT_THROW(build_morph({a}), Error);
    EXPECT_THROW(build_morph({a, SphereSet{}}), Error);
    const Morph m = build_morph({a, b});
    EXPECT_THROW(interpolate_morph(m, std::nan("")), Error);
    EXPECT_EQ(interpolate_morph(m, 7.0).centers, m.keys[1].centers);  // clamped
}
