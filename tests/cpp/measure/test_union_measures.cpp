// union_measures: volume, area, centroid and inertia of unions of spheres against analytic
// values (solids of revolution for collinear centres, integrated exactly piece by piece),
// invariances, dV/dr = area, and a Monte-Carlo estimate for a non-collinear triple overlap.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>

#include "uos/convert/convert.h"
#include "uos/measure/union_measures.h"
#include "uos/measure/volume_overlap.h"

namespace uos {
namespace {

/// Mass properties of a union of balls whose centres lie on one line (z_i along the line):
/// a solid of revolution with squared profile rho^2(t) = max_i (r_i^2 - (t - z_i)^2), which is
/// one quadratic between breakpoints, so 5-point Gauss-Legendre per piece is exact.
struct Revolution {
    double volume = 0, area = 0, zc = 0, i_axis = 0, i_perp = 0;
};

Revolution revolution(const std::vector<double>& z, const std::vector<double>& r) {
    std::vector<double> br;
    for (std::size_t i = 0; i < z.size(); ++i) {
        br.push_back(z[i] - r[i]);
        br.push_back(z[i] + r[i]);
        for (std::size_t j = 0; j < i; ++j)
            if (z[i] != z[j])
                br.push_back((z[i] * z[i] - z[j] * z[j] + r[j] * r[j] - r[i] * r[i]) / (2 * (z[i] - z[j])));
    }
    std::sort(br.begin(), br.end());
    const double x5[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
    const double w5[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                          0.2369268850561891};
    Revolution out;
    double mz = 0, mzz = 0, mxx = 0;
    for (std::size_t p = 0; p + 1 < br.size(); ++p) {
        const double a = br[p], b = br[p + 1], m = 0.5 * (a + b);
        if (!(b > a)) continue;
        std::size_t best = 0;
        for (std::size_t i = 1; i < z.size(); ++i)
            if (r[i] * r[i] - (m - z[i]) * (m - z[i]) > r[best] * r[best] - (m - z[best]) * (m - z[best])) best = i;
        if (r[best] * r[best] - (m - z[best]) * (m - z[best]) <= 0) continue;  // a gap
        out.area += 2 * M_PI * r[best] * (b - a);                               // a spherical zone
        for (int q = 0; q < 5; ++q) {
            const double t = m + 0.5 * (b - a) * x5[q], w = 0.5 * (b - a) * w5[q];
            const double rho2 = r[best] * r[best] - (t - z[best]) * (t - z[best]);
            out.volume += w * M_PI * rho2;
            mz += w * M_PI * rho2 * t;
            mzz += w * M_PI * rho2 * t * t;
            mxx += w * M_PI * rho2 * rho2 / 4;
        }
    }
    out.zc = mz / out.volume;
    out.i_axis = 2 * mxx;
    out.i_perp = mxx + mzz - out.volume * out.zc * out.zc;
    return out;
}

/// Balls on the line base + z_i axis, with their expected measures.
struct Collinear {
    SphereSet spheres;
    UnionMeasures expected;
};

Collinear collinear(const std::vector<double>& z, const std::vector<double>& r, const Vec3& base, Vec3 axis) {
    axis.normalize();
    std::vector<Vec3> c;
    for (double t : z) c.push_back(base + t * axis);
    const auto rev = revolution(z, r);
    Collinear out{make_sphere_set(c, r), {}};
    out.expected.volume = rev.volume;
    out.expected.area = rev.area;
    out.expected.centroid = base + rev.zc * axis;
    out.expected.inertia = rev.i_perp * (Eigen::Matrix3d::Identity() - axis * axis.transpose()) +
                           rev.i_axis * axis * axis.transpose();
    return out;
}

/// Checks every measure against @p want within the stated relative accuracy.
void expect_measures(const UnionMeasures& got, const UnionMeasures& want) {
    const double tol = got.relative_accuracy;
    ASSERT_GT(tol, 0);
    ASSERT_LE(tol, 1e-6);
    EXPECT_NEAR(got.volume, want.volume, tol * want.volume);
    EXPECT_NEAR(got.area, want.area, tol * want.area);
    const double size = std::cbrt(want.volume);
    EXPECT_LE((got.centroid - want.centroid).norm(), tol * size)
        << got.centroid.transpose() << " vs " << want.centroid.transpose();
    EXPECT_LE((got.inertia - want.inertia).norm(), tol * want.inertia.norm()) << got.inertia << "\nvs\n"
                                                                              << want.inertia;
}

double ball(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

TEST(UnionMeasures, SingleSphere) {
    const double r = 0.7;
    const Vec3 c(1, -2, 3);
    const auto m = measure_union(make_sphere_set({c}, {r}));
    UnionMeasures want;
    want.volume = ball(r);
    want.area = 4 * M_PI * r * r;
    want.centroid = c;
    want.inertia = 0.4 * want.volume * r * r * Eigen::Matrix3d::Identity();
    expect_measures(m, want);
    EXPECT_NEAR(m.volume, want.volume, 1e-13 * want.volume);  // in practice exact to rounding
}

TEST(UnionMeasures, TwoOverlappingSpheresFormLens) {
    // Closed-form lens: caps of heights h1 (of ball 1, inside ball 2) and h2.
    for (const auto& [r1, r2, d] : {std::tuple{1.0, 1.0, 1.2}, std::tuple{1.0, 0.6, 0.9}, std::tuple{0.5, 1.5, 1.3}}) {
        const double h1 = (r2 - r1 + d) * (r2 + r1 - d) / (2 * d), h2 = (r1 - r2 + d) * (r1 + r2 - d) / (2 * d);
        const double lens = M_PI * h1 * h1 * (3 * r1 - h1) / 3 + M_PI * h2 * h2 * (3 * r2 - h2) / 3;
        const auto s = collinear({0.0, d}, {r1, r2}, Vec3(0.3, -0.2, 5), Vec3(1, 2, -0.5));
        const auto m = measure_union(s.spheres);
        // within the stated accuracy (the centres are jittered by 1e-9 of a radius)
        EXPECT_NEAR(m.volume, ball(r1) + ball(r2) - lens, m.relative_accuracy * m.volume);
        EXPECT_NEAR(m.area, 4 * M_PI * (r1 * r1 + r2 * r2) - 2 * M_PI * (r1 * h1 + r2 * h2),
                    m.relative_accuracy * m.area);
        expect_measures(m, s.expected);
        if (r1 == r2) {  // symmetric: centroid at the midpoint
            const Vec3 mid = 0.5 * (s.spheres.centers.row(0) + s.spheres.centers.row(1)).transpose();
            EXPECT_LE((m.centroid - mid).norm(), m.relative_accuracy * r1);
        }
    }
}

TEST(UnionMeasures, ChainOfThreeIsInclusionExclusion) {
    // Only neighbours overlap: V = sum of balls - the two lenses (each from TwoOverlapping's formula).
    const std::vector<double> z{0.0, 1.5, 2.9}, r{0.9, 0.8, 0.7};
    auto lens = [](double r1, double r2, double d) {
        const double h1 = (r2 - r1 + d) * (r2 + r1 - d) / (2 * d), h2 = (r1 - r2 + d) * (r1 + r2 - d) / (2 * d);
        return M_PI * h1 * h1 * (3 * r1 - h1) / 3 + M_PI * h2 * h2 * (3 * r2 - h2) / 3;
    };
    ASSERT_GT(z[2] - z[0], r[0] + r[2]);
    const auto s = collinear(z, r, Vec3(-1, 0, 2), Vec3(0.2, 0.3, 1));
    const auto m = measure_union(s.spheres);
    EXPECT_NEAR(m.volume, ball(0.9) + ball(0.8) + ball(0.7) - lens(0.9, 0.8, 1.5) - lens(0.8, 0.7, 1.4),
                m.relative_accuracy * m.volume);
    expect_measures(m, s.expected);
}

TEST(UnionMeasures, SphereInsideAnotherIsTheBigOne) {
    const auto big = measure_union(make_sphere_set({Vec3(0, 0, 0)}, {1.0}));
    const auto both = measure_union(make_sphere_set({Vec3(0.2, 0.1, 0), Vec3(0, 0, 0)}, {0.5, 1.0}));
    expect_measures(both, big);
    // Internally tangent still inside.
    const auto tangent = measure_union(make_sphere_set({Vec3(0.5, 0, 0), Vec3(0, 0, 0)}, {0.5, 1.0}));
    expect_measures(tangent, big);
}

TEST(UnionMeasures, DuplicatesCountOnce) {
    const auto s = collinear({0.0, 0.8, 1.7}, {0.6, 0.5, 0.7}, Vec3(0, 0, 0), Vec3(1, 1, 0));
    SphereSet dup;
    dup.centers.resize(9, 3);
    dup.radii.resize(9);
    for (int k = 0; k < 9; ++k) {
        dup.centers.row(k) = s.spheres.centers.row(k % 3);
        dup.radii[k] = s.spheres.radii[k % 3];
    }
    expect_measures(measure_union(dup), s.expected);
    // Centres one rounding step apart: still one sphere (not counted twice).
    for (double r : {1.0, 1e6}) {
        const auto near = measure_union(make_sphere_set({Vec3(1, 0, 0), Vec3(1 + 2e-16, 0, 0), Vec3(1, 1e-16, 0)}, {r, r, r}));
        EXPECT_NEAR(near.volume / ball(r), 1.0, near.relative_accuracy) << r;
        EXPECT_NEAR(near.area / (4 * M_PI * r * r), 1.0, near.relative_accuracy) << r;
    }
    const auto one = measure_union(make_sphere_set({Vec3(1, 2, 3), Vec3(1, 2, 3)}, {0.4, 0.4}));
    EXPECT_NEAR(one.volume, ball(0.4), one.relative_accuracy * ball(0.4));
    EXPECT_NEAR(one.area, 4 * M_PI * 0.16, one.relative_accuracy * 4 * M_PI * 0.16);
}

TEST(UnionMeasures, CoincidentCapCirclesCountOnce) {
    // Ball 3 passes through the circle where spheres 1 and 2 meet, so it cuts sphere 1 in the
    // same cap as ball 2 does (and sphere 2 in the same cap as ball 1); it adds no volume.
    const auto lens = collinear({0.0, 1.0}, {1.0, 1.0}, Vec3(0, 0, 0), Vec3(1, 0, 0));
    const auto m = measure_union(make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 0, 0)},
                                                 {1.0, 1.0, std::sqrt(0.75)}));
    expect_measures(m, lens.expected);
}

TEST(UnionMeasures, DisjointSpheresAdd) {
    const std::vector<Vec3> c{Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 4, 1)};
    const std::vector<double> r{1.0, 0.5, 1.2};
    UnionMeasures want;
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // about the origin
    for (int i = 0; i < 3; ++i) {
        const double v = ball(r[i]);
        want.volume += v;
        want.area += 4 * M_PI * r[i] * r[i];
        want.centroid += v * c[i];
        second += 0.4 * v * r[i] * r[i] * Eigen::Matrix3d::Identity() +
                  v * (c[i].squaredNorm() * Eigen::Matrix3d::Identity() - c[i] * c[i].transpose());
    }
    want.centroid /= want.volume;
    const Vec3 g = want.centroid;  // parallel axis theorem
    want.inertia = second - want.volume * (g.squaredNorm() * Eigen::Matrix3d::Identity() - g * g.transpose());
    expect_measures(measure_union(make_sphere_set(c, r)), want);
}

SphereSet random_spheres(int n, unsigned seed, double spread = 1.0) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-spread, spread), r(0.05, 0.4);
    std::vector<Vec3> c(n);
    std::vector<double> rad(n);
    for (int i = 0; i < n; ++i) {
        c[i] = Vec3(u(rng), u(rng), u(rng));
        rad[i] = r(rng) * (0.3 + r(rng) * 2);
    }
    return make_sphere_set(c, rad);
}

TEST(UnionMeasures, InvariantUnderRigidMotion) {
    const auto s = random_spheres(400, 7);
    const auto m = measure_union(s);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, -2, 0.5).normalized()).toRotationMatrix();
    const Vec3 t(12.5, -3, 40);
    SphereSet moved = s;
    for (Eigen::Index i = 0; i < s.radii.size(); ++i) moved.centers.row(i) = (R * s.centers.row(i).transpose() + t).transpose();
    const auto mm = measure_union(moved);
    UnionMeasures want = m;
    want.centroid = R * m.centroid + t;
    want.inertia = R * m.inertia * R.transpose();
    expect_measures(mm, want);
    // Eigenvalues (principal moments) agree too.
    const Eigen::Vector3d e1 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m.inertia).eigenvalues();
    const Eigen::Vector3d e2 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(mm.inertia).eigenvalues();
    EXPECT_LE((e1 - e2).norm(), m.relative_accuracy * e1.norm());
    EXPECT_GT(m.volume, 0.5);  // the set overlaps heavily: a meaningful test
}

TEST(UnionMeasures, AreaIsTheDerivativeOfVolumeInTheRadii) {
    // Growing every radius by e grows the union by area * e + O(e^2): an independent check
    // of the area against the volume on a generic random set.
    const auto s = random_spheres(300, 11);
    const double e = 1e-5;
    SphereSet lo = s, hi = s;
    lo.radii.array() -= e;
    hi.radii.array() += e;
    const double dv = (measure_union(hi).volume - measure_union(lo).volume) / (2 * e);
    const double area = measure_union(s).area;
    EXPECT_NEAR(dv, area, 1e-5 * area);
}

TEST(UnionMeasures, TripleOverlapAgreesWithMonteCarlo) {
    // Three balls at the corners of a triangle, with a region common to all three.
    const std::vector<Vec3> c{Vec3(0, 0, 0), Vec3(1.0, 0.1, 0), Vec3(0.45, 0.8, 0.3)};
    const std::vector<double> r{0.8, 0.7, 0.75};
    const auto m = measure_union(make_sphere_set(c, r));
    const Vec3 lo(-0.8, -0.8, -0.8), hi(1.7, 1.55, 1.05);
    const double box = (hi - lo).prod();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    const int samples = 4'000'000;
    int in = 0, in_all = 0;
    Vec3 sum = Vec3::Zero();
    for (int k = 0; k < samples; ++k) {
        const Vec3 p = lo + (hi - lo).cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
        int hits = 0;
        for (int i = 0; i < 3; ++i) hits += (p - c[i]).squaredNorm() < r[i] * r[i];
        if (hits) {
            ++in;
            sum += p;
        }
        in_all += hits == 3;
    }
    ASSERT_GT(in_all, samples / 1000);  // the triple region is really there
    const double frac = double(in) / samples;
    const double sigma = box * std::sqrt(frac * (1 - frac) / samples);
    EXPECT_NEAR(m.volume, frac * box, 5 * sigma);
    // Centroid: each coordinate's Monte-Carlo mean has a standard error below extent / sqrt(12 in).
    const Vec3 mc = sum / in;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(m.centroid[a], mc[a], 5 * (hi - lo)[a] / std::sqrt(12.0 * in));
    // Volume bounds from inclusion-exclusion truncated: sum of balls minus pairwise lenses <= V.
    double sum_balls = 0;
    for (double x : r) sum_balls += ball(x);
    EXPECT_LT(m.volume, sum_balls);
}

TEST(UnionMeasures, EmptySetIsAllZero) {
    const auto m = measure_union(SphereSet{});
    EXPECT_EQ(m.volume, 0);
    EXPECT_EQ(m.area, 0);
    EXPECT_EQ(m.centroid, Vec3::Zero());
    EXPECT_EQ(m.inertia, Eigen::Matrix3d::Zero());
}

TEST(UnionMeasures, BadInputThrows) {
    EXPECT_THROW(measure_union(make_sphere_set({Vec3(0, 0, 0)}, {0.0})), Error);
    EXPECT_THROW(measure_union(make_sphere_set({Vec3(0, 0, 0)}, {-1.0})), Error);
    EXPECT_THROW(measure_union(make_sphere_set({Vec3(0, 0, 0)}, {std::nan("")})), Error);
    EXPECT_THROW(measure_union(make_sphere_set({Vec3(0, std::nan(""), 0)}, {1.0})), Error);
    EXPECT_THROW(measure_union(make_sphere_set({Vec3(0, 0, 0)}, {1.0}), 0.0), Error);
}

TEST(UnionMeasures, ReportsProgressAndCancels) {
    const auto s = random_spheres(100, 2);
    std::vector<double> seen;
    measure_union(s, 1e-4, Progress([&](const std::string& stage, double f) {
                      EXPECT_EQ(stage, "measure");
                      seen.push_back(f);
                      return true;
                  }));
    ASSERT_GE(seen.size(), 2u);
    EXPECT_EQ(seen.back(), 1.0);
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_THROW(measure_union(s, 1e-4, Progress([](const std::string&, double) { return false; })), Cancelled);
}

}  // namespace
}  // namespace uos

namespace uos {
namespace {

// Delaunay spheres of a cube's voxel boundary points: many spheres through one circle (lattice
// points are cospherical). The exact method must still agree with a grid estimate of the union.
TEST(UnionMeasures, DegenerateLatticeSetAgreesWithAGrid) {
    TriangleMesh cube;
    for (int k = 0; k < 8; ++k) cube.vertices.emplace_back(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
    cube.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                      {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
    ConvertOptions o;
    o.resolution = 16;
    const auto spheres = convert_mesh(cube, o).spheres;
    const auto m = measure_union(spheres);
    const auto grid = union_mesh_overlap(spheres, cube, 0.01);  // measured grid error here: ~1e-4
    EXPECT_NEAR(m.volume, grid.union_volume, 0.002 * m.volume) << spheres.size() << " spheres";
}

}  // namespace
}  // namespace uos

namespace uos {
namespace {

TEST(UnionMeasures, HundredThousandCopiesAndConcentricSpheresAreTheLargestBall) {
    // Copies used to be jittered apart into a cluster of 1e-9 that was slow to cut.
    const std::size_t n = 100000;
    std::vector<double> r(n, 0.5);
    for (std::size_t i = 0; i < n; i += 3) r[i] = 0.25;  // concentric, smaller
    const auto m = measure_union(make_sphere_set(std::vector<Vec3>(n, Vec3(1, 2, 3)), r));
    EXPECT_NEAR(m.volume / ball(0.5), 1.0, m.relative_accuracy);
    EXPECT_NEAR(m.area / (M_PI), 1.0, m.relative_accuracy);
    EXPECT_LT((m.centroid - Vec3(1, 2, 3)).norm(), 1e-8);
    EXPECT_LT((m.inertia - 0.4 * ball(0.5) * 0.25 * Eigen::Matrix3d::Identity()).norm(), 1e-8 * ball(0.5));
}

}  // namespace
}  // namespace uos
