// Redundant spheres (thesis 4.2.3): against a brute-force power-cell test that uses no
// triangulation (all pairs of spheres; candidate enumeration and CGAL's exact QP solver),
// against volume sampling, union preservation on random and clustered bunny spheres,
// hand-made cases for each path of the implementation, bad input and progress.
#include <CGAL/Gmpzf.h>
#include <CGAL/QP_functions.h>
#include <CGAL/QP_models.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "test_support.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/simplify/redundant_spheres.h"
#include "uos/simplify/simplify_sphericity.h"
#include "uos/surface/union_surface.h"

namespace uos {
namespace {

Vec3 center(const SphereSet& s, std::size_t i) { return s.centers.row(Eigen::Index(i)).transpose(); }
double radius(const SphereSet& s, std::size_t i) { return s.radii[Eigen::Index(i)]; }

bool identical(const SphereSet& s, std::size_t i, std::size_t j) {
    return center(s, i) == center(s, j) && radius(s, i) == radius(s, j);
}

/// Constraints n . y <= h of sphere i's power cell against every other sphere, in
/// coordinates centred on c_i (identical spheres give 0 <= 0 and are left out).
void cell_constraints(const SphereSet& s, std::size_t i, std::vector<Vec3>& n, std::vector<double>& h) {
    n.clear();
    h.clear();
    const double ri = radius(s, i);
    for (std::size_t j = 0; j < s.size(); ++j) {
        if (j == i || identical(s, i, j)) continue;
        const Vec3 d = center(s, j) - center(s, i);
        n.push_back(d);
        h.push_back(0.5 * (d.squaredNorm() + ri * ri - radius(s, j) * radius(s, j)));
    }
}

/// min |y|^2 over {n_j . y <= h_j}, +infinity when empty: the minimum is the projection of
/// the origin onto the affine hull of at most 3 active constraints with independent
/// normals, so enumerate all subsets of size 0..3 (O(m^4): tiny sets only).
double min_norm_enumerated(const std::vector<Vec3>& n, const std::vector<double>& h) {
    const std::size_t m = n.size();
    double scale = 1e-300;
    for (std::size_t j = 0; j < m; ++j) scale = std::max(scale, std::abs(h[j]) + n[j].norm());
    auto feasible = [&](const Vec3& y) {
        for (std::size_t j = 0; j < m; ++j)
            if (n[j].dot(y) > h[j] + 1e-9 * (std::abs(h[j]) + n[j].norm() * (y.norm() + 1e-3 * scale))) return false;
        return true;
    };
    double best = std::numeric_limits<double>::infinity();
    auto consider = [&](const Vec3& y) {
        if (y.allFinite() && y.squaredNorm() < best && feasible(y)) best = y.squaredNorm();
    };
    consider(Vec3::Zero());
    for (std::size_t a = 0; a < m; ++a) {
        if (n[a].squaredNorm() > 0) consider(h[a] / n[a].squaredNorm() * n[a]);
        for (std::size_t b = a + 1; b < m; ++b) {
            Eigen::Matrix<double, 2, 3> N;
            N << n[a].transpose(), n[b].transpose();
            const Eigen::Matrix2d G = N * N.transpose();
            if (std::abs(G.determinant()) > 1e-12 * G(0, 0) * G(1, 1))
                consider(N.transpose() * G.inverse() * Eigen::Vector2d(h[a], h[b]));
            for (std::size_t c = b + 1; c < m; ++c) {
                Eigen::Matrix3d M;
                M << n[a].transpose(), n[b].transpose(), n[c].transpose();
                if (std::abs(M.determinant()) > 1e-9 * n[a].norm() * n[b].norm() * n[c].norm())
                    consider(M.partialPivLu().solve(Vec3(h[a], h[b], h[c])));
            }
        }
    }
    return best;
}

/// The same minimum with CGAL's exact QP solver (on the double-rounded constraints).
double min_norm_qp(const std::vector<Vec3>& n, const std::vector<double>& h) {
    CGAL::Quadratic_program<double> qp(CGAL::SMALLER, false, 0, false, 0);  // free variables
    for (int k = 0; k < 3; ++k) qp.set_d(k, k, 2.0);                         // objective |y|^2
    for (std::size_t j = 0; j < n.size(); ++j) {
        for (int k = 0; k < 3; ++k) qp.set_a(k, int(j), n[j][k]);
        qp.set_b(int(j), h[j]);
    }
    if (n.empty()) return 0.0;
    const auto s = CGAL::solve_quadratic_program(qp, CGAL::Gmpzf());
    if (s.is_infeasible()) return std::numeric_limits<double>::infinity();
    EXPECT_TRUE(s.is_optimal());
    return CGAL::to_double(s.objective_value());
}

struct Brute {
    std::vector<std::size_t> redundant;
    std::size_t ambiguous = 0;  ///< |min - r^2| within 1e-7 r^2: the verdict rests on rounding
};

/// Sphere i is redundant iff an identical sphere has a lower index, or
/// min over its cell (against all others) of |y|^2 exceeds r_i^2.
Brute brute_redundant(const SphereSet& s, bool use_qp) {
    Brute out;
    std::vector<Vec3> n;
    std::vector<double> h;
    for (std::size_t i = 0; i < s.size(); ++i) {
        bool dup = false;
        for (std::size_t j = 0; j < i && !dup; ++j) dup = identical(s, i, j);
        if (dup) {
            out.redundant.push_back(i);
            continue;
        }
        cell_constraints(s, i, n, h);
        const double m = use_qp ? min_norm_qp(n, h) : min_norm_enumerated(n, h);
        const double r2 = radius(s, i) * radius(s, i);
        if (std::abs(m - r2) < 1e-7 * r2) ++out.ambiguous;
        if (m > r2) out.redundant.push_back(i);
    }
    return out;
}

Vec3 random_in_ball(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1, 1);
    for (;;) {
        const Vec3 p(u(rng), u(rng), u(rng));
        if (p.squaredNorm() <= 1) return p;
    }
}

/// Heavily overlapping spheres: centres in the unit cube, radii log-uniform over a factor 10;
/// some exact duplicates, some concentric spheres, some small spheres internally
/// near-tangent to a larger one (inside or sticking out by 1e-6 of the radius).
SphereSet random_spheres(std::size_t n, std::uint64_t seed, double rmax = 0.3, int flat_axes = 0) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Vec3> c;
    std::vector<double> r;
    while (c.size() < n) {
        const double kind = u(rng);
        if (kind < 0.05 && !c.empty()) {  // duplicate
            const std::size_t j = std::size_t(u(rng) * double(c.size()));
            c.push_back(c[j]);
            r.push_back(r[j]);
        } else if (kind < 0.08 && !c.empty()) {  // concentric
            const std::size_t j = std::size_t(u(rng) * double(c.size()));
            c.push_back(c[j]);
            r.push_back(r[j] * (0.5 + u(rng)));
        } else if (kind < 0.18 && !c.empty()) {  // internally near-tangent
            const std::size_t j = std::size_t(u(rng) * double(c.size()));
            Vec3 dir = random_in_ball(rng);
            for (int a = 3 - flat_axes; a < 3; ++a) dir[a] = 0;
            if (dir.norm() < 1e-3) continue;
            dir.normalize();
            const double rs = r[j] * (0.2 + 0.5 * u(rng));
            const double gap = (u(rng) < 0.5 ? 1e-6 : -1e-6) * rs;
            c.push_back(c[j] + (r[j] - rs - gap) * dir);
            r.push_back(rs);
        } else {
            Vec3 p(u(rng), u(rng), u(rng));
            for (int a = 3 - flat_axes; a < 3; ++a) p[a] = 0.5;
            c.push_back(p);
            r.push_back(rmax * std::pow(10.0, -u(rng)));
        }
    }
    return make_sphere_set(c, r);
}

/// For each sphere, @p samples points of its ball (radius shrunk by 1e-9): a point in no
/// other ball proves the sphere exposed. Returns per sphere whether it is exposed, and
/// checks that every sampled point of every ball lies in a ball that is kept.
std::vector<char> sample_balls(const SphereSet& s, const std::vector<std::size_t>& redundant, int samples,
                               std::uint64_t seed) {
    std::vector<char> removed(s.size(), 0), exposed(s.size(), 0);
    for (auto i : redundant) removed[i] = 1;
    std::mt19937_64 rng(seed);
    std::size_t lost = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
        for (int k = 0; k < samples; ++k) {
            const Vec3 p = center(s, i) + radius(s, i) * (1 - 1e-9) * random_in_ball(rng);
            bool in_other = false, in_kept = false;
            for (std::size_t j = 0; j < s.size(); ++j) {
                if ((p - center(s, j)).squaredNorm() > radius(s, j) * radius(s, j)) continue;
                in_kept = in_kept || !removed[j];
                in_other = in_other || j != i;
            }
            if (!in_other) exposed[i] = 1;
            if (!in_kept && ++lost <= 5) ADD_FAILURE() << "point " << p.transpose() << " of sphere " << i << " lost";
        }
    EXPECT_EQ(lost, 0u);
    return exposed;
}

void expect_matches_brute_force(const SphereSet& s, bool use_qp, std::uint64_t seed, std::size_t* reported = nullptr) {
    const auto found = find_redundant_spheres(s);
    const Brute brute = brute_redundant(s, use_qp);
    EXPECT_EQ(brute.ambiguous, 0u) << "a borderline case would make the comparison meaningless";
    EXPECT_EQ(found, brute.redundant);
    const auto exposed = sample_balls(s, found, 300, seed);
    std::size_t n_exposed = 0;
    for (auto i : found) EXPECT_FALSE(exposed[i]) << "sphere " << i << " is reported but has an exposed point";
    for (char e : exposed) n_exposed += e;
    EXPECT_GT(n_exposed, s.size() / 10);  // the sampling does see exposed spheres
    if (reported) *reported = found.size();
}

TEST(RedundantSpheres, MatchesEnumeratedPowerCellsOnSmallSets) {
    std::size_t total = 0;
    for (std::uint64_t seed = 1; seed <= 8; ++seed)
        for (std::size_t n : {20, 45}) {
            SCOPED_TRACE("seed " + std::to_string(seed) + " n " + std::to_string(n));
            std::size_t k = 0;
            expect_matches_brute_force(random_spheres(n, seed, 0.35), false, seed, &k);
            total += k;
        }
    EXPECT_GT(total, 100u) << "the sets should have many redundant spheres";
}

TEST(RedundantSpheres, MatchesExactQpOnLargerSets) {
    for (std::uint64_t seed = 11; seed <= 14; ++seed)
        for (std::size_t n : {100, 300}) {
            SCOPED_TRACE("seed " + std::to_string(seed) + " n " + std::to_string(n));
            std::size_t k = 0;
            expect_matches_brute_force(random_spheres(n, seed, n == 300 ? 0.2 : 0.3), true, seed, &k);
            EXPECT_GT(k, n / 5);
        }
}

TEST(RedundantSpheres, MatchesBruteForceWithCoplanarAndCollinearCentres) {
    for (std::uint64_t seed = 21; seed <= 24; ++seed) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        expect_matches_brute_force(random_spheres(60, seed, 0.3, 1), false, seed);  // z = 0.5
        // y = z = 0.5: few spheres reach out of such a crowded line.
        const auto line = random_spheres(40, seed, 0.2, 2);
        const auto found = find_redundant_spheres(line);
        EXPECT_EQ(found, brute_redundant(line, false).redundant);
        EXPECT_EQ(found, brute_redundant(line, true).redundant);
        sample_balls(line, found, 300, seed);
    }
}

TEST(RedundantSpheres, SimpleCases) {
    EXPECT_TRUE(find_redundant_spheres(SphereSet{}).empty());
    EXPECT_TRUE(find_redundant_spheres(make_sphere_set({Vec3(1, 2, 3)}, {0.5})).empty());
    // Inside another (in either order), two disjoint, two overlapping.
    EXPECT_EQ(find_redundant_spheres(make_sphere_set({Vec3(0, 0, 0), Vec3(0.3, 0, 0)}, {1.0, 0.5})),
              std::vector<std::size_t>{1});
    EXPECT_EQ(find_redundant_spheres(make_sphere_set({Vec3(0.3, 0, 0), Vec3(0, 0, 0)}, {0.5, 1.0})),
              std::vector<std::size_t>{0});
    EXPECT_TRUE(find_redundant_spheres(make_sphere_set({Vec3(0, 0, 0), Vec3(3, 0, 0)}, {1.0, 1.0})).empty());
    EXPECT_TRUE(find_redundant_spheres(make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {1.0, 0.8})).empty());
    // Identical spheres: all but the lowest index; concentric: all but the largest.
    EXPECT_EQ(find_redundant_spheres(make_sphere_set({Vec3(1, 1, 1), Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(1, 1, 1)},
                                                     {0.5, 0.2, 0.5, 0.5})),
              (std::vector<std::size_t>{2, 3}));
    EXPECT_EQ(find_redundant_spheres(make_sphere_set({Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0)}, {1.0, 2.0, 0.5})),
              (std::vector<std::size_t>{0, 2}));
    // Collinear centres: 1 inside 0; 2 and 3 stick out.
    EXPECT_EQ(find_redundant_spheres(make_sphere_set({Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(1.5, 0, 0), Vec3(-1, 0, 0)},
                                                     {1.0, 0.3, 0.8, 0.3})),
              std::vector<std::size_t>{1});
    // Coplanar centres on a grid of equal overlapping spheres, with small ones inside.
    std::vector<Vec3> c;
    std::vector<double> r;
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) {
            c.emplace_back(i, j, 0);
            r.push_back(0.8);
            c.emplace_back(i + 0.3, j, 0);
            r.push_back(0.4);  // inside the big one: 0.3 + 0.4 < 0.8
        }
    std::vector<std::size_t> odd;
    for (std::size_t k = 1; k < c.size(); k += 2) odd.push_back(k);
    EXPECT_EQ(find_redundant_spheres(make_sphere_set(c, r)), odd);
}

/// Four far spheres so that the triangulation is 3-dimensional without touching the rest.
void add_far(std::vector<Vec3>& c, std::vector<double>& r) {
    for (const Vec3& p : {Vec3(20, 0, 0), Vec3(-20, 3, 0), Vec3(0, 20, 5), Vec3(1, -4, 20)}) {
        c.push_back(p);
        r.push_back(0.5);
    }
}

TEST(RedundantSpheres, SixAroundWithATinyGap) {
    // Six spheres at +-a e_k of radius rho around the unit ball. They cover it iff
    // rho^2 >= 1 + a^2 - 2 a / sqrt(3) (the diagonal points on its surface); its power cell
    // is the cube |y_k| <= (1 + a^2 - rho^2) / (2 a).
    const double a = 0.5, cover2 = 1 + a * a - 2 * a / std::sqrt(3.0);
    auto six = [&](double rho2) {
        std::vector<Vec3> c{Vec3::Zero()};
        std::vector<double> r{1.0};
        for (int k = 0; k < 3; ++k)
            for (double s : {-a, a}) {
                Vec3 p = Vec3::Zero();
                p[k] = s;
                c.push_back(p);
                r.push_back(std::sqrt(rho2));
            }
        return make_sphere_set(c, r);
    };
    // A tiny gap at the diagonals: not redundant (and the gap is really there).
    const auto gap = six(cover2 * (1 - 1e-6));
    EXPECT_TRUE(find_redundant_spheres(gap).empty());
    const Vec3 d = Vec3::Ones().normalized() * (1 - 1e-9);
    for (std::size_t j = 1; j < gap.size(); ++j) EXPECT_GT((d - center(gap, j)).norm(), radius(gap, j));
    // Covered, but the cube still holds the centre: the power criterion keeps it (it is
    // sufficient, not necessary, for lying in the union of the others).
    EXPECT_TRUE(find_redundant_spheres(six(cover2 * 1.01)).empty());
    // The cube is empty (the centre sphere is hidden): redundant.
    EXPECT_EQ(find_redundant_spheres(six((1 + a * a) * 1.001)), std::vector<std::size_t>{0});
}

TEST(RedundantSpheres, NearTangentThroughAFace) {
    // Small sphere inside the unit ball iff d <= 0.8; its centre lies outside its power cell
    // (pow of the big ball there is lower), so the ball-cell test goes through the face.
    for (double eps : {1e-6, -1e-6, 1e-3, -1e-3}) {
        std::vector<Vec3> c{Vec3::Zero(), Vec3(0.8 - eps, 0, 0)};
        std::vector<double> r{1.0, 0.2};
        add_far(c, r);
        const auto found = find_redundant_spheres(make_sphere_set(c, r));
        EXPECT_EQ(found, eps > 0 ? std::vector<std::size_t>{1} : std::vector<std::size_t>{}) << eps;
    }
}

TEST(RedundantSpheres, NearTangentThroughAnEdge) {
    // Two unit balls at x = -+0.5 meet in a crease circle of radius sqrt(0.75); a small
    // sphere at (0, y, 0) reaches out of both iff y + r > sqrt(0.75). Its cell is a wedge
    // whose edge is closest to the centre.
    const double rs = 0.1, crease = std::sqrt(0.75);
    for (double eps : {1e-6, -1e-6, 1e-3, -1e-3}) {
        std::vector<Vec3> c{Vec3(-0.5, 0, 0), Vec3(0.5, 0, 0), Vec3(0, crease - rs - eps, 0.0)};
        std::vector<double> r{1.0, 1.0, rs};
        add_far(c, r);
        const auto s = make_sphere_set(c, r);
        const auto found = find_redundant_spheres(s);
        EXPECT_EQ(found, eps > 0 ? std::vector<std::size_t>{2} : std::vector<std::size_t>{}) << eps;
        EXPECT_EQ(found, brute_redundant(s, false).redundant) << eps;
    }
}

TEST(RedundantSpheres, NearTangentThroughAVertex) {
    // Three unit balls with centres 0.6 from the z axis meet at the triple point (0, 0, 0.8);
    // a small sphere below it on the axis reaches out iff it reaches that point, where its
    // cell (a cone around the axis) has its apex.
    const double rs = 0.1;
    for (double eps : {1e-6, -1e-6, 1e-3, -1e-3}) {
        std::vector<Vec3> c;
        std::vector<double> r;
        for (int k = 0; k < 3; ++k) {
            const double t = 2 * M_PI * k / 3;
            c.emplace_back(0.6 * std::cos(t), 0.6 * std::sin(t), 0.0);
            r.push_back(1.0);
        }
        c.emplace_back(0.0, 0.0, 0.8 - rs - eps);
        r.push_back(rs);
        add_far(c, r);
        const auto s = make_sphere_set(c, r);
        const auto found = find_redundant_spheres(s);
        EXPECT_EQ(found, eps > 0 ? std::vector<std::size_t>{3} : std::vector<std::size_t>{}) << eps;
        EXPECT_EQ(found, brute_redundant(s, false).redundant) << eps;
    }
}

TEST(RedundantSpheres, ClusteredBunnyKeepsItsUnion) {
    ConvertOptions o;
    o.resolution = 64;
    const auto dense = convert_mesh(read_mesh(test::cgal_mesh("bunny00.off")), o).spheres;
    const auto clustered = cluster_by_sphericity(dense, 0.93).spheres;
    std::vector<std::size_t> kept;
    const auto reduced = remove_redundant_spheres(clustered, &kept);
    const auto redundant = find_redundant_spheres(clustered);
    std::cout << "[          ] bunny: " << dense.size() << " dense, " << clustered.size() << " clustered, "
              << redundant.size() << " redundant\n";
    ASSERT_GT(redundant.size(), 0u);
    ASSERT_EQ(kept.size() + redundant.size(), clustered.size());
    ASSERT_EQ(reduced.size(), kept.size());
    for (std::size_t k = 0; k < kept.size(); ++k) {
        ASSERT_EQ(reduced.radii[Eigen::Index(k)], radius(clustered, kept[k]));
        ASSERT_EQ(reduced.centers.row(Eigen::Index(k)), clustered.centers.row(Eigen::Index(kept[k])));
    }
    // Points of the removed balls lie in the reduced union (the kept balls hold the rest).
    const UnionIndex index(reduced);
    std::mt19937_64 rng(7);
    std::size_t lost = 0;
    for (auto i : redundant)
        for (int k = 0; k < 200; ++k) {
            const Vec3 p = center(clustered, i) + radius(clustered, i) * (1 - 1e-9) * random_in_ball(rng);
            if (!(index.depth(p) >= -1e-12) && ++lost <= 5)
                ADD_FAILURE() << "point " << p.transpose() << " of removed sphere " << i << " is lost";
        }
    EXPECT_EQ(lost, 0u);
    // Removing spheres only enlarges the cells of the others: nothing new becomes redundant.
    EXPECT_TRUE(find_redundant_spheres(reduced).empty());
}

TEST(RedundantSpheres, TwoHundredThousandSpheres) {
    // Dense-model-like input: overlapping spheres on a jittered lattice with varied radii.
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Vec3> c;
    std::vector<double> r;
    const int side = 59;  // 59^3 = 205,379
    for (int i = 0; i < side; ++i)
        for (int j = 0; j < side; ++j)
            for (int k = 0; k < side; ++k) {
                c.emplace_back(i + 0.4 * u(rng), j + 0.4 * u(rng), k + 0.4 * u(rng));
                r.push_back(0.3 + 1.2 * u(rng) * u(rng));
            }
    const auto s = make_sphere_set(c, r);
    const auto found = find_redundant_spheres(s);
    std::cout << "[          ] " << s.size() << " spheres: " << found.size() << " redundant\n";
    EXPECT_GT(found.size(), s.size() / 20);
}

TEST(RedundantSpheres, BadInputThrowsAndProgressReports) {
    auto bad = [](double r, double x) {
        return make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(x, 0, 0)}, {1.0, 1.0, r});
    };
    for (const auto& s : {bad(0.0, 2), bad(-1.0, 2), bad(std::nan(""), 2),
                          bad(std::numeric_limits<double>::infinity(), 2), bad(1.0, std::nan("")),
                          bad(1.0, std::numeric_limits<double>::infinity())}) {
        try {
            find_redundant_spheres(s);
            ADD_FAILURE() << "no exception";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("sphere 2"), std::string::npos) << e.what();
        }
    }
    const auto s = random_spheres(2000, 5);
    std::vector<std::pair<std::string, double>> seen;
    const auto found = find_redundant_spheres(s, Progress([&](const std::string& stage, double f) {
                                                  seen.emplace_back(stage, f);
                                                  return true;
                                              }));
    ASSERT_GT(seen.size(), 3u);
    for (std::size_t k = 0; k < seen.size(); ++k) {
        EXPECT_EQ(seen[k].first, "redundant");
        if (k) EXPECT_GE(seen[k].second, seen[k - 1].second);
    }
    EXPECT_EQ(seen.back().second, 1.0);
    int calls = 0;
    EXPECT_THROW(find_redundant_spheres(s, Progress([&](const std::string&, double) { return ++calls < 3; })),
                 Cancelled);
}

}  // namespace
}  // namespace uos
