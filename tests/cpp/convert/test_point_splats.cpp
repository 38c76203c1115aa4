// point_splats: point areas sum to the sampled area and splats keep their normals.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "test_sampling.h"
#include "test_shapes.h"
#include "test_support.h"
#include "uos/convert/conversion_route.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/convert/internal/fast_winding_number.h"
#include "uos/io/mesh_io.h"
#include "uos/convert/internal/point_splats.h"
#include "uos/convert/ray_cast_sampling.h"
#include "uos/surface/union_surface.h"

namespace uos {
namespace {

TEST(PointAreas, SumToTheSampledAreaAndSplatsKeepTheirNormals) {
    // Uniform random samples of a unit sphere (area 4 pi) and of a 2 x 1 rectangle (area 2).
    const auto sphere = test::uv_sphere(Vec3::Zero(), 1.0, 64, 128);
    std::vector<Vec3> n;
    const auto p = test::surface_samples(sphere, 20000, 3, &n);
    const auto a = point_areas(p);
    double total = 0;
    for (double x : a) total += x;
    std::printf("sphere: sum of point areas %.4f (4 pi = %.4f)\n", total, 4 * M_PI);
    EXPECT_NEAR(total / (4 * M_PI), 1.0, 0.1);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Vec3> flat;
    for (int i = 0; i < 20000; ++i) flat.emplace_back(2 * u(rng), u(rng), 0.0);
    double flat_total = 0;
    for (double x : point_areas(flat)) flat_total += x;
    std::printf("rectangle: sum of point areas %.4f (2)\n", flat_total);
    EXPECT_NEAR(flat_total / 2.0, 1.0, 0.15);  // points at the border stand for a little more
    // A copy of a point adds no area.
    auto doubled = p;
    doubled.insert(doubled.end(), p.begin(), p.begin() + 100);
    const auto b = point_areas(doubled);
    double doubled_total = 0;
    for (double x : b) doubled_total += x;
    EXPECT_NEAR(doubled_total, total, 1e-9 * total);
    // The splats: two triangles per point, of its area, facing along its normal; far away
    // their winding number is the points' dipole sum, and inside the sphere it is 1.
    const auto splats = oriented_point_splats(p, n, a);
    ASSERT_EQ(splats.triangles.size(), 2 * p.size());
    for (std::size_t i = 0; i < 50; ++i) {
        const auto& t0 = splats.triangles[2 * i];
        const Vec3 &x = splats.vertices[t0[0]], &y = splats.vertices[t0[1]], &z = splats.vertices[t0[2]];
        EXPECT_NEAR((y - x).cross(z - x).norm(), a[i], 1e-12 * a[i] + 1e-15);  // half the square: a / 2 x 2
        EXPECT_GT((y - x).cross(z - x).normalized().dot(n[i]), 1 - 1e-9);
    }
    const FastWindingNumber w(splats);
    EXPECT_NEAR(w(Vec3(0.1, -0.2, 0.3)), 1.0, 0.05);
    EXPECT_NEAR(w(Vec3(0, 0, 0)), 1.0, 0.05);
    EXPECT_NEAR(w(Vec3(2.5, 0, 0)), 0.0, 0.05);
    EXPECT_GT(oriented_points_volume(p, n, a), 0.9 * 4.0 / 3.0 * M_PI);
}

}  // namespace
}  // namespace uos
