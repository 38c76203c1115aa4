// fast_winding_number: solid angles, and the fast winding number against brute force on
// CGAL's real meshes.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <map>

#include "test_sampling.h"
#include "test_shapes.h"
#include "test_support.h"
#include "uos/convert/conversion_route.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/convert/internal/fast_winding_number.h"
#include "uos/io/mesh_io.h"
#include "uos/convert/internal/mesh_orientation.h"
#include "uos/measure/surface_distance.h"
#include "uos/surface/union_surface.h"

namespace uos {
namespace {

using test::surface_samples;
using test::union_iou;


const std::vector<std::string>& real_meshes() {
    static const std::vector<std::string> names = {"bunny00.off", "knot1.off", "hand.off"};
    return names;
}

TEST(FastWindingNumber, SolidAngleOfATriangleAndOfAClosedMesh) {
    // A face of the unit cube seen from the centre subtends 4 pi / 6; its two triangles each half.
    const Vec3 q(0.5, 0.5, 0.5);
    EXPECT_NEAR(triangle_solid_angle(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0), q) +
                    triangle_solid_angle(Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(1, 0, 0), q),
                4 * M_PI / 6, 1e-12);
    const auto box = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1), 3);
    EXPECT_NEAR(winding_number_exact(box, q), 1.0, 1e-12);
    EXPECT_NEAR(winding_number_exact(box, Vec3(1.5, 0.2, 0.3)), 0.0, 1e-12);
    const FastWindingNumber fast(box);
    EXPECT_NEAR(fast(q), 1.0, 1e-9);
    EXPECT_NEAR(fast(Vec3(3, 2, 1)), 0.0, 1e-9);
}

TEST(FastWindingNumber, AgreesWithBruteForceOnRealMeshes) {
    // The stated tolerance of fast_winding_number.h: |w - exact| < 1e-2 at beta = 2 (mean about 1e-3).
    for (const auto& name : real_meshes()) {
        const auto mesh = read_mesh(test::cgal_mesh(name));
        Vec3 lo, hi;
        mesh_bounds(mesh, lo, hi);
        const Vec3 pad = 0.15 * (hi - lo);
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(0, 1);
        // 10000 points, fewer on the bunny (75k faces): the brute force costs points x faces.
        const std::size_t n = std::min<std::size_t>(10000, 64000000 / mesh.triangles.size());
        std::vector<Vec3> points(n);
        for (auto& p : points)
            p = (lo - pad).array() + (hi - lo + 2 * pad).array() * Vec3(u(rng), u(rng), u(rng)).array();
        const FastWindingNumber fast(mesh);
        const auto w = fast.evaluate(points);
        std::vector<double> exact(points.size());
        tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) { exact[i] = winding_number_exact(mesh, points[i]); });
        double worst = 0;
        std::size_t sign_errors = 0, decided = 0, inside = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
            worst = std::max(worst, std::abs(w[i] - exact[i]));
            if (std::abs(exact[i] - 0.5) > 0.1) {
                ++decided;
                sign_errors += (w[i] > 0.5) != (exact[i] > 0.5);
                inside += exact[i] > 0.5;
            }
        }
        std::printf("%s: max |w - exact| = %.2e over %zu points (%zu inside)\n", name.c_str(), worst, points.size(),
                    inside);
        EXPECT_LT(worst, 1e-2) << name;
        EXPECT_EQ(sign_errors, 0u) << name;
        EXPECT_GT(inside, n / 100) << name << ": the test points must reach inside";
        EXPECT_GT(decided, 9 * n / 10) << name;
    }
}

}  // namespace
}  // namespace uos
