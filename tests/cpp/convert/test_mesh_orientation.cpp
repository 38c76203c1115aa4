// mesh_orientation: soups are welded and every part turned to face outwards, with what was
// changed counted; the signed volume is that of the solid.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <utility>

#include "test_shapes.h"
#include "uos/convert/internal/mesh_orientation.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using test::box_mesh;
using test::combined;

TriangleMesh flipped(TriangleMesh m) {
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
    return m;
}

Vec3 normal(const TriangleMesh& m, const std::array<std::uint32_t, 3>& t) {
    return (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
}

Vec3 centroid(const TriangleMesh& m, const std::array<std::uint32_t, 3>& t) {
    return (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
}

// Consistently oriented: no directed edge twice, and each has its reverse (closed) or not.
std::size_t repeated_directed_edges(const TriangleMesh& m) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> count;
    std::size_t repeated = 0;
    for (const auto& t : m.triangles)
        for (int i = 0; i < 3; ++i) repeated += ++count[{t[i], t[(i + 1) % 3]}] > 1;
    return repeated;
}

TEST(MeshOrientation, ASoupOfABoxIsWeldedAndFacesOutwards) {
    const Vec3 lo(1, 2, 3), hi(2, 4, 3.5), centre = (lo + hi) / 2;
    const TriangleMesh box = box_mesh(lo, hi, 2);
    // Every triangle with its own corners, shuffled, about half turned inwards.
    std::mt19937 rng(5);
    TriangleMesh soup;
    std::size_t inward = 0;
    for (auto t : box.triangles) {
        if (rng() % 2) std::swap(t[1], t[2]), ++inward;
        const auto base = std::uint32_t(soup.vertices.size());
        for (auto v : t) soup.vertices.push_back(box.vertices[v]);
        soup.triangles.push_back({base, base + 1, base + 2});
    }
    ASSERT_GT(inward, 0u);
    const OrientedMesh o = orient_outward(soup);
    EXPECT_EQ(o.mesh.vertices.size(), 26u);  // the 3 x 3 x 3 grid's surface points
    EXPECT_EQ(o.mesh.triangles.size(), box.triangles.size());
    EXPECT_EQ(o.parts, 1u);
    EXPECT_EQ(o.flipped_faces, inward);
    EXPECT_FALSE(o.inside_out);
    EXPECT_EQ(repeated_directed_edges(o.mesh), 0u);
    for (const auto& t : o.mesh.triangles) EXPECT_GT(normal(o.mesh, t).dot(centroid(o.mesh, t) - centre), 0);
    EXPECT_NEAR(signed_volume(o.mesh), 1.0 * 2.0 * 0.5, 1e-12);
}

TEST(MeshOrientation, InsideOutWholesAndPartsAreTurned) {
    const TriangleMesh a = box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1), 1);
    const TriangleMesh inverted = flipped(a);
    const OrientedMesh o = orient_outward(inverted);
    EXPECT_EQ(o.parts, 1u);
    EXPECT_EQ(o.flipped_parts, 1u);
    EXPECT_EQ(o.flipped_faces, a.triangles.size());
    EXPECT_TRUE(o.inside_out);
    EXPECT_NEAR(signed_volume(o.mesh), 1.0, 1e-12);

    // A small box facing inwards beside a unit one: one part turned, the whole not inside out.
    const TriangleMesh small = flipped(box_mesh(Vec3(3, 0, 0), Vec3(3.5, 0.5, 0.5), 1));
    const OrientedMesh two = orient_outward(combined(a, small));
    EXPECT_EQ(two.parts, 2u);
    EXPECT_EQ(two.flipped_parts, 1u);
    EXPECT_EQ(two.flipped_faces, small.triangles.size());
    EXPECT_FALSE(two.inside_out);
    EXPECT_NEAR(signed_volume(two.mesh), 1.0 + 0.125, 1e-12);
    // A large inward box (more than three times the outward one): the whole is inside out.
    const TriangleMesh large = flipped(box_mesh(Vec3(3, 0, 0), Vec3(5, 2, 2), 1));
    const OrientedMesh big = orient_outward(combined(a, large));
    EXPECT_EQ(big.flipped_parts, 1u);
    EXPECT_TRUE(big.inside_out);
    EXPECT_NEAR(signed_volume(big.mesh), 1.0 + 8.0, 1e-12);
}

TEST(MeshOrientation, SheetsKeepAConsistentOrientationAndDegenerateFacesGo) {
    TriangleMesh sheet = test::square_sheet(1.0, 4);
    const std::size_t n = sheet.triangles.size();
    std::swap(sheet.triangles[5][1], sheet.triangles[5][2]);  // one face against the others
    sheet.triangles.push_back({0, 0, 1});                      // degenerate: dropped
    const OrientedMesh o = orient_outward(sheet);
    EXPECT_EQ(o.mesh.triangles.size(), n);
    EXPECT_EQ(o.parts, 1u);
    EXPECT_EQ(o.flipped_parts, 0u);  // a sheet encloses nothing: no part is turned for volume
    EXPECT_FALSE(o.inside_out);
    EXPECT_EQ(repeated_directed_edges(o.mesh), 0u);
    // CGAL makes the sheet consistent one way or the other: one face or all the rest turned.
    EXPECT_TRUE(o.flipped_faces == 1 || o.flipped_faces == n - 1) << o.flipped_faces;
    const double z = normal(o.mesh, o.mesh.triangles[0]).z();
    for (const auto& t : o.mesh.triangles) EXPECT_GT(normal(o.mesh, t).z() * z, 0);

    TriangleMesh none;
    none.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
    none.triangles = {{0, 0, 1}, {1, 1, 1}};
    EXPECT_THROW(orient_outward(none), Error);
}

TEST(MeshOrientation, SignedVolumeDoesNotDependOnWhereTheSolidIs) {
    const TriangleMesh far = box_mesh(Vec3(1e3, 1e3, 1e3), Vec3(1e3 + 2, 1e3 + 1, 1e3 + 1), 3);
    EXPECT_NEAR(signed_volume(far), 2.0, 1e-9);
    EXPECT_NEAR(signed_volume(flipped(far)), -2.0, 1e-9);
    EXPECT_EQ(signed_volume(TriangleMesh{}), 0.0);
}

}  // namespace
}  // namespace uos
