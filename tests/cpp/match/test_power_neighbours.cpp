// power_neighbours: the regular triangulation's edges are the pairs of power cells that share
// a face, checked against faces found by brute force; local_power_neighbours keeps a subset.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>

#include "uos/core/error.h"
#include "uos/match/internal/power_neighbours.h"

namespace uos {
namespace {

using Graph = std::vector<std::vector<std::uint32_t>>;

SphereSet random_spheres(int n, unsigned seed, double side, double r_lo, double r_hi) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, side), r(r_lo, r_hi);
    std::vector<Vec3> c;
    std::vector<double> rad;
    for (int i = 0; i < n; ++i) {
        c.emplace_back(u(rng), u(rng), u(rng));
        rad.push_back(r(rng));
    }
    return make_sphere_set(c, rad);
}

// Sorted, without repeats or self, and symmetric.
void expect_well_formed(const Graph& g) {
    for (std::uint32_t i = 0; i < g.size(); ++i) {
        EXPECT_TRUE(std::is_sorted(g[i].begin(), g[i].end())) << i;
        EXPECT_EQ(std::adjacent_find(g[i].begin(), g[i].end()), g[i].end()) << i;
        for (const std::uint32_t j : g[i]) {
            ASSERT_LT(j, g.size());
            EXPECT_NE(j, i);
            EXPECT_TRUE(std::binary_search(g[j].begin(), g[j].end(), i)) << i << " - " << j;
        }
    }
}

TEST(PowerNeighbours, EveryFaceFoundByBruteForceIsAnEdge) {
    // Brute force: at random points, the two spheres of least power, when their powers agree
    // to within a small margin, own cells that meet there (the point is near their face).
    // Faces of any size are found so only when they are large enough to be hit; the check is
    // that every face found is in the triangulation, and that most edges are found.
    const SphereSet s = random_spheres(40, 3, 10.0, 0.5, 1.5);
    const Graph g = power_neighbours(s);
    ASSERT_EQ(g.size(), s.size());
    expect_well_formed(g);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(1.0, 9.0);
    std::set<std::pair<std::uint32_t, std::uint32_t>> found;
    for (int k = 0; k < 400000; ++k) {
        const Vec3 x(u(rng), u(rng), u(rng));
        double p0 = 1e300, p1 = 1e300;
        std::uint32_t i0 = 0, i1 = 0;
        for (std::uint32_t i = 0; i < s.size(); ++i) {
            const double p = (x - s.centers.row(i).transpose()).squaredNorm() - s.radii[i] * s.radii[i];
            if (p < p0) p1 = p0, i1 = i0, p0 = p, i0 = i;
            else if (p < p1) p1 = p, i1 = i;
        }
        if (p1 - p0 < 0.05) found.insert({std::min(i0, i1), std::max(i0, i1)});
    }
    std::size_t edges = 0;
    for (const auto& n : g) edges += n.size();
    edges /= 2;
    for (const auto& [i, j] : found) EXPECT_TRUE(std::binary_search(g[i].begin(), g[i].end(), j)) << i << " - " << j;
    EXPECT_GT(found.size(), edges / 2);  // the probe sees most faces, so it tests something
}

TEST(PowerNeighbours, ChainHiddenAndDuplicateSpheres) {
    // Equal spheres on a line: each cell is a slab between its two neighbours.
    const auto chain = power_neighbours(
        make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(3, 0, 0)}, {0.8, 0.8, 0.8, 0.8}));
    EXPECT_EQ(chain, (Graph{{1}, {0, 2}, {1, 3}, {2}}));
    // Four spheres of radius 1.2 on the unit sphere's regular tetrahedron and a small one at
    // the centre: its lifted point (0, -r^2) lies above the plane of the others (1 - R^2)
    // when R^2 > 1 + r^2, so its power cell is empty.
    const double a = 1.0 / std::sqrt(3.0);
    const std::vector<Vec3> tet = {Vec3(a, a, a), Vec3(a, -a, -a), Vec3(-a, a, -a), Vec3(-a, -a, a)};
    std::vector<Vec3> c = tet;
    c.push_back(Vec3::Zero());
    const auto hidden = power_neighbours(make_sphere_set(c, {1.2, 1.2, 1.2, 1.2, 0.1}));
    EXPECT_TRUE(hidden[4].empty());
    for (std::uint32_t i = 0; i < 4; ++i) {
        std::vector<std::uint32_t> others;
        for (std::uint32_t j = 0; j < 4; ++j)
            if (j != i) others.push_back(j);
        EXPECT_EQ(hidden[i], others) << i;
    }
    // With radius 0.9 the small sphere is not hidden: it meets all four.
    const auto shown = power_neighbours(make_sphere_set(c, {0.9, 0.9, 0.9, 0.9, 0.1}));
    EXPECT_EQ(shown[4], (std::vector<std::uint32_t>{0, 1, 2, 3}));
    // A duplicate: one copy keeps the cell, the other has none, and nobody lists it.
    c = tet;
    c.push_back(tet[0]);
    const auto twice = power_neighbours(make_sphere_set(c, {0.5, 0.5, 0.5, 0.5, 0.5}));
    expect_well_formed(twice);
    EXPECT_TRUE(twice[0].empty() != twice[4].empty());
    EXPECT_EQ(twice[1].size(), 3u);
}

TEST(PowerNeighbours, LocalNeighboursAreASubsetAndAlmostAllOfAGenericSet) {
    const SphereSet s = random_spheres(1000, 8, 10.0, 0.2, 0.6);
    const auto all = power_neighbours(s);
    std::vector<std::vector<double>> ratio;
    const auto local = local_power_neighbours(s, 100.0, &ratio);
    expect_well_formed(local);
    ASSERT_EQ(ratio.size(), s.size());
    std::size_t n_all = 0, n_local = 0;
    for (std::size_t i = 0; i < all.size(); ++i) {
        n_all += all[i].size();
        n_local += local[i].size();
        EXPECT_EQ(ratio[i].size(), all[i].size()) << i;  // one ratio per triangulation edge
        EXPECT_TRUE(std::includes(all[i].begin(), all[i].end(), local[i].begin(), local[i].end()));
        // Kept exactly when its face is within the reach.
        const auto kept = std::count_if(ratio[i].begin(), ratio[i].end(), [](double d) { return d <= 100.0; });
        EXPECT_EQ(std::size_t(kept), local[i].size()) << i;
    }
    EXPECT_GE(double(n_local), 0.999 * double(n_all));
    // An unbounded reach keeps every edge.
    EXPECT_EQ(local_power_neighbours(s, 1e300), all);
}

TEST(PowerNeighbours, BadSpheresAndReachAreErrors) {
    const SphereSet good = make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {0.5, 0.5});
    EXPECT_THROW(local_power_neighbours(good, -1.0), Error);
    EXPECT_THROW(local_power_neighbours(good, std::nan("")), Error);
    SphereSet bad = good;
    bad.radii[1] = -0.5;
    EXPECT_THROW(power_neighbours(bad), Error);
    bad = good;
    bad.centers(0, 2) = std::nan("");
    EXPECT_THROW(power_neighbours(bad), Error);
    EXPECT_TRUE(power_neighbours(SphereSet{}).empty());
}

}  // namespace
}  // namespace uos
