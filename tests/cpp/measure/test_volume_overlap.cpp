// volume_overlap: grid IoU of a union of spheres and a closed mesh against exact values
// (polyhedra against balls they contain or are contained in, a box against balls cut by
// its faces), and a real model against its own spheres.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "test_support.h"
#include "uos/convert/convert.h"
#include "uos/io/mesh_io.h"
#include "uos/measure/union_measures.h"
#include "uos/measure/volume_overlap.h"

namespace uos {
namespace {

/// An icosphere of radius @p r around @p c: an icosahedron subdivided @p levels times, its
/// vertices on the sphere (so the polyhedron lies inside the ball).
TriangleMesh icosphere(const Vec3& c, double r, int levels) {
    const double t = (1 + std::sqrt(5.0)) / 2;
    std::vector<Vec3> v{{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                        {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (auto& p : v) p.normalize();
    std::vector<std::array<std::uint32_t, 3>> f{{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
        auto middle = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            v.push_back((v[a] + v[b]).normalized());
            return mid[key] = std::uint32_t(v.size() - 1);
        };
        std::vector<std::array<std::uint32_t, 3>> g;
        for (const auto& [a, b, d] : f) {
            const auto ab = middle(a, b), bd = middle(b, d), da = middle(d, a);
            g.push_back({a, ab, da});
            g.push_back({b, bd, ab});
            g.push_back({d, da, bd});
            g.push_back({ab, bd, da});
        }
        f = std::move(g);
    }
    TriangleMesh m;
    for (const auto& p : v) m.vertices.push_back(c + r * p);
    m.triangles = f;
    return m;
}

/// The box [lo, hi] as 12 triangles.
TriangleMesh box(const Vec3& lo, const Vec3& hi) {
    TriangleMesh m;
    for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
    const std::uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& f : q) {
        m.triangles.push_back({f[0], f[1], f[2]});
        m.triangles.push_back({f[0], f[2], f[3]});
    }
    return m;
}

/// Exact volume of a closed, consistently oriented polyhedron.
double polyhedron_volume(const TriangleMesh& m) {
    double v = 0;
    for (const auto& t : m.triangles) v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6;
    return std::abs(v);
}

double ball(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

TEST(VolumeOverlap, SphereMeshAgainstBalls) {
    const Vec3 c(0.3, -1.2, 2.0);
    const auto mesh = icosphere(c, 1.0, 4);  // 5120 triangles
    const double poly = polyhedron_volume(mesh);
    ASSERT_NEAR(poly, ball(1.0), 0.01 * ball(1.0));

    // The same ball holds the polyhedron: IoU = poly / ball.
    const auto same = union_mesh_overlap(make_sphere_set({c}, {1.0}), mesh);
    EXPECT_NEAR(same.cell_size, 2.0 / 256, 1e-12);
    EXPECT_GT(same.accuracy, 0);
    EXPECT_LT(same.accuracy, 0.2);
    EXPECT_NEAR(same.iou, poly / ball(1.0), same.accuracy);
    // The bound is a worst case: the boundary cells' errors cancel, here to well under a tenth of it.
    EXPECT_NEAR(same.iou, poly / ball(1.0), 0.1 * same.accuracy);
    EXPECT_NEAR(same.mesh_volume, poly, 0.01 * poly);
    EXPECT_NEAR(same.union_volume, ball(1.0), 0.01 * ball(1.0));

    // A ball of half the radius lies inside the polyhedron: IoU = ball(1/2) / poly, about 1/8.
    const auto half = union_mesh_overlap(make_sphere_set({c}, {0.5}), mesh);
    EXPECT_NEAR(half.iou, ball(0.5) / poly, half.accuracy);
    EXPECT_NEAR(half.iou, 0.125, 0.002 + half.accuracy);
    EXPECT_NEAR(half.intersection, half.union_volume, 1e-12);  // every sampled union cell is in the mesh

    // A disjoint ball: nothing in common, exactly.
    const auto apart = union_mesh_overlap(make_sphere_set({c + Vec3(2.5, 0, 0)}, {1.0}), mesh);
    EXPECT_EQ(apart.intersection, 0.0);
    EXPECT_EQ(apart.iou, 0.0);
    EXPECT_NEAR(apart.union_volume, ball(1.0), 0.02 * ball(1.0));
}

TEST(VolumeOverlap, BoxAgainstBallsCutByItsFaces) {
    // Faces off the sample lattice (multiples of the cell size), so no sample sits on one.
    const Vec3 lo(-1.0031, -0.9973, -1.0017), hi = lo + Vec3(2, 2, 2), mid = 0.5 * (lo + hi);
    const auto mesh = box(lo, hi);
    const double r = 0.5, h = 1.0 / 128;
    // Centred on a face: half the ball is inside; on a corner: an eighth.
    for (const auto& [centre, inside] :
         {std::pair{Vec3(hi.x(), mid.y(), mid.z()), 0.5}, std::pair{hi, 0.125}}) {
        const auto o = union_mesh_overlap(make_sphere_set({centre}, {r}), mesh, h);
        const double I = inside * ball(r), want = I / (8 + ball(r) - I);
        EXPECT_EQ(o.cell_size, h);
        EXPECT_NEAR(o.iou, want, o.accuracy) << centre.transpose();
        // Mis-sampled cells lie within half a cell diagonal of a surface.
        EXPECT_NEAR(o.mesh_volume, 8.0, 24 * std::sqrt(3.0) * h);
        EXPECT_NEAR(o.intersection, I, (inside * 4 * M_PI * r * r + 3 * inside * M_PI * r * r) * std::sqrt(3.0) * h);
    }
    // Two balls, one inside the box and one outside it.
    const auto two = union_mesh_overlap(make_sphere_set({mid, mid + Vec3(2.5, 0, 0)}, {0.6, 0.4}), mesh, h);
    EXPECT_NEAR(two.iou, ball(0.6) / (8 + ball(0.4)), two.accuracy);
}

TEST(VolumeOverlap, BunnyAgainstItsSpheres) {
    const auto mesh = read_mesh(test::cgal_mesh("bunny00.off"));
    ConvertOptions options;
    options.resolution = 64;
    const auto spheres = convert_mesh(mesh, options).spheres;
    ASSERT_GT(spheres.size(), 1000u);
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const auto o = union_mesh_overlap(spheres, mesh, (hi - lo).maxCoeff() / 128);
    EXPECT_GT(o.iou, 0.95);
    EXPECT_LE(o.iou, 1.0);
    EXPECT_LT(o.accuracy, 1.0);
    // The inside spheres barely leave the solid: almost all the union is in the mesh.
    EXPECT_GT(o.intersection / o.union_volume, 0.95);
    EXPECT_GT(o.intersection / o.mesh_volume, 0.95);
    // The grid's union volume agrees with the exact one; the mis-sampled cells lie in a shell
    // about the boundary under a cell diagonal thick.
    const auto exact = measure_union(spheres);
    EXPECT_NEAR(o.union_volume, exact.volume, exact.area * std::sqrt(3.0) * o.cell_size);
    EXPECT_NEAR(o.union_volume, exact.volume, 0.01 * exact.volume);
}

TEST(VolumeOverlap, BadInputThrows) {
    const auto mesh = box(Vec3(0, 0, 0), Vec3(1, 1, 1));
    const auto s = make_sphere_set({Vec3(0.5, 0.5, 0.5)}, {0.3});
    TriangleMesh open = mesh;
    open.triangles.pop_back();
    EXPECT_THROW(union_mesh_overlap(s, open), Error);
    TriangleMesh bad = mesh;
    bad.triangles[0][1] = 99;
    EXPECT_THROW(union_mesh_overlap(s, bad), Error);
    EXPECT_THROW(union_mesh_overlap(s, TriangleMesh{}), Error);
    // Closed but flat: a tetrahedron with its four vertices in one plane.
    TriangleMesh flat;
    flat.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.3, 0.3, 0)};
    flat.triangles = {{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {2, 3, 0}};
    EXPECT_THROW(union_mesh_overlap(s, flat, 0.05), Error);
    EXPECT_THROW(union_mesh_overlap(s, mesh, -1.0), Error);
    EXPECT_THROW(union_mesh_overlap(s, mesh, 1e-4), Error);  // over 2^31 cells
    EXPECT_THROW(union_mesh_overlap(make_sphere_set({Vec3(0, 0, 0)}, {0.0}), mesh), Error);
    EXPECT_THROW(union_mesh_overlap(make_sphere_set({Vec3(0, 0, 0)}, {std::nan("")}), mesh), Error);
}

TEST(VolumeOverlap, ReportsProgressAndCancels) {
    const auto mesh = box(Vec3(0, 0, 0), Vec3(1, 1, 1));
    const auto s = make_sphere_set({Vec3(0.5, 0.5, 0.5)}, {0.3});
    double last = -1;
    union_mesh_overlap(s, mesh, 0.0, Progress([&](const std::string& stage, double f) {
                           EXPECT_EQ(stage, "overlap");
                           EXPECT_GE(f, last);
                           last = f;
                           return true;
                       }));
    EXPECT_EQ(last, 1.0);
    EXPECT_THROW(union_mesh_overlap(s, mesh, 0.0, Progress([](const std::string&, double) { return false; })),
                 Cancelled);
}

TEST(VolumeOverlap, SameAtAnyScaleAndForCopiesOfTheBalls) {
    // In cell units internally: at 1e-9 OpenVDB refused the voxel size; copies of a ball
    // were each filled in (100,000 of them took minutes).
    // (Sizes off the sampling lattice, so that rounding moves no sample across a surface.)
    const TriangleMesh mesh = box(Vec3(-0.97, -1.01, -0.99), Vec3(1.03, 0.98, 1.011));
    const SphereSet balls = make_sphere_set({Vec3(0.013, 0.021, -0.017), Vec3(1.01, 0.49, 0.003)}, {1.0013, 0.6017});
    const VolumeOverlap ref = union_mesh_overlap(balls, mesh, 0.0473);
    for (const double scale : {1e-9, 1e9}) {
        TriangleMesh m = mesh;
        for (Vec3& v : m.vertices) v *= scale;
        SphereSet s = balls;
        s.centers *= scale;
        s.radii *= scale;
        const VolumeOverlap o = union_mesh_overlap(s, m, 0.0473 * scale);
        EXPECT_NEAR(o.iou, ref.iou, 1e-9) << scale;
        EXPECT_NEAR(o.union_volume / (scale * scale * scale), ref.union_volume, 1e-9 * ref.union_volume) << scale;
    }
    const std::size_t n = 100000;
    std::vector<Vec3> c(n, balls.centers.row(0).transpose());
    std::vector<double> r(n, balls.radii[0]);
    c[1] = balls.centers.row(1).transpose();
    r[1] = balls.radii[1];
    const VolumeOverlap copies = union_mesh_overlap(make_sphere_set(c, r), mesh, 0.0473);
    EXPECT_NEAR(copies.iou, ref.iou, 1e-12);
}

}  // namespace
}  // namespace uos
