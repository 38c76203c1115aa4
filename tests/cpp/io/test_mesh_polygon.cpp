// detail::add_polygon (native/src/io/mesh_polygon.cpp), the step every mesh reader ends a face
// with: a polygon becomes a fan of triangles around its first corner, and a face of fewer than
// three corners or with a corner out of range is an Error whose message starts with `where`.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "io/mesh_file_readers.h"
#include "test_errors.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using Triangles = std::vector<std::array<std::uint32_t, 3>>;

/// A mesh of @p n vertices (on the x axis) and no triangles.
TriangleMesh vertices_only(int n) {
    TriangleMesh m;
    for (int i = 0; i < n; ++i) m.vertices.emplace_back(i, 0, 0);
    return m;
}

using test::error_of;

TEST(MeshPolygon, ATriangleIsAppendedAsItIs) {
    TriangleMesh m = vertices_only(3);
    detail::add_polygon(m, {2, 0, 1}, "x: ");
    EXPECT_EQ(m.triangles, (Triangles{{2, 0, 1}}));
    EXPECT_EQ(m.vertices.size(), 3u);  // the vertices are not touched
}

TEST(MeshPolygon, AnNGonIsAFanOfNMinusTwoTrianglesAroundItsFirstCorner) {
    TriangleMesh m = vertices_only(7);
    detail::add_polygon(m, {3, 4, 5, 6}, "x: ");  // a quad: 2 triangles
    EXPECT_EQ(m.triangles, (Triangles{{3, 4, 5}, {3, 5, 6}}));
    // A pentagon out of order, appended after what is there: 3 triangles, the quad's kept.
    detail::add_polygon(m, {6, 0, 2, 1, 4}, "x: ");
    EXPECT_EQ(m.triangles, (Triangles{{3, 4, 5}, {3, 5, 6}, {6, 0, 2}, {6, 2, 1}, {6, 1, 4}}));
    // A heptagon using every vertex, the last (6) included: 5 triangles.
    TriangleMesh h = vertices_only(7);
    detail::add_polygon(h, {0, 1, 2, 3, 4, 5, 6}, "x: ");
    EXPECT_EQ(h.triangles, (Triangles{{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 6}}));
}

TEST(MeshPolygon, FewerThanThreeCornersIsAnErrorPrefixedByWhere) {
    for (const std::vector<long long>& corners : {std::vector<long long>{}, {0}, {0, 1}}) {
        TriangleMesh m = vertices_only(3);
        const std::string where = "model.off: line 7: ";
        const std::string what = error_of([&] { detail::add_polygon(m, corners, where); });
        EXPECT_EQ(what, where + "a face needs at least 3 corners, this one has " + std::to_string(corners.size()));
    }
}

TEST(MeshPolygon, ACornerOutOfRangeIsAnErrorPrefixedByWhere) {
    const std::string where = "cube.ply: face 3: ";
    // One past the last vertex, far past it, and negative; anywhere in the polygon.
    for (const auto& [polygon, bad] : std::vector<std::pair<std::vector<long long>, long long>>{
             {{0, 1, 5}, 5}, {{5, 0, 1}, 5}, {{0, 1, 2, 3, 100000000000LL}, 100000000000LL}, {{0, -1, 2}, -1}}) {
        const std::vector<long long>& corners = polygon;  // C++17 lambdas cannot capture a binding
        TriangleMesh m = vertices_only(5);
        const std::string what = error_of([&] { detail::add_polygon(m, corners, where); });
        EXPECT_EQ(what, where + "the face uses vertex " + std::to_string(bad) +
                            " but there are 5 vertices (numbered from 0)");
    }
    // Without vertices every corner is out of range.
    TriangleMesh none;
    EXPECT_EQ(error_of([&] { detail::add_polygon(none, {0, 0, 0}, ""); }),
              "the face uses vertex 0 but there are 0 vertices (numbered from 0)");
}

}  // namespace
}  // namespace uos
