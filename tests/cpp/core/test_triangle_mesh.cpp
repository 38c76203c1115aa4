// Triangle meshes (uos/core/triangle_mesh.h): validate_mesh and require_area refuse what no
// route can use, naming the mesh and the offending vertex or triangle; mesh_bounds and
// mesh_area against hand-known answers, counting only what the triangles use.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "test_shapes.h"
#include "uos/core/error.h"
#include "uos/core/triangle_mesh.h"

namespace uos {
namespace {

/// The message of the Error validate_mesh throws ("" when it throws none).
std::string invalid(const TriangleMesh& m, const std::string& what = "part.stl") {
    try {
        validate_mesh(m, what);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

/// The message of the Error require_area throws ("" when it throws none).
std::string no_area(const TriangleMesh& m, const std::string& what = "part.stl") {
    try {
        require_area(m, what);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

/// The unit right tetrahedron (0, e_x, e_y, e_z), outward faces.
TriangleMesh tetrahedron() {
    TriangleMesh m;
    m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
    m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    return m;
}

TEST(TriangleMesh, AValidMeshPasses) {
    EXPECT_EQ(invalid(tetrahedron()), "");
    EXPECT_EQ(invalid(test::box_mesh(Vec3(-1, -2, -3), Vec3(1, 2, 3), 3)), "");
    // Coordinates up to 1e30 in magnitude are taken; unused vertices are allowed.
    TriangleMesh m = tetrahedron();
    m.vertices[3] = Vec3(0, 0, -1e30);
    m.vertices.push_back(Vec3(1e30, 1e30, 1e30));
    EXPECT_EQ(invalid(m), "");
}

TEST(TriangleMesh, EmptyMeshesNameTheCounts) {
    EXPECT_EQ(invalid(TriangleMesh{}), "part.stl: the mesh is empty (0 vertices, 0 triangles)");
    TriangleMesh no_faces = tetrahedron();
    no_faces.triangles.clear();
    EXPECT_EQ(invalid(no_faces), "part.stl: the mesh is empty (4 vertices, 0 triangles)");
    TriangleMesh no_vertices;
    no_vertices.triangles = {{0, 1, 2}};
    EXPECT_EQ(invalid(no_vertices, "robot link 'arm'"),
              "robot link 'arm': the mesh is empty (0 vertices, 1 triangles)");
}

TEST(TriangleMesh, NonFiniteAndHugeCoordinatesNameTheVertex) {
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    for (const Vec3 bad : {Vec3(nan, 0, 0), Vec3(0, inf, 0), Vec3(0, 0, -inf)}) {
        TriangleMesh m = tetrahedron();
        m.vertices[2] = bad;
        EXPECT_EQ(invalid(m), "part.stl: vertex 2 has a NaN or infinite coordinate") << bad.transpose();
    }
    for (const Vec3 bad : {Vec3(1.0000001e30, 0, 0), Vec3(0, -2e30, 0), Vec3(0, 0, 1e300)}) {
        TriangleMesh m = tetrahedron();
        m.vertices[1] = bad;
        EXPECT_EQ(invalid(m), "part.stl: vertex 1 has a coordinate beyond 1e30 in magnitude") << bad.transpose();
    }
    // A vertex no triangle uses is checked too, and the first bad one is named.
    TriangleMesh m = tetrahedron();
    m.vertices.push_back(Vec3(nan, nan, nan));
    m.vertices.push_back(Vec3(inf, 0, 0));
    EXPECT_EQ(invalid(m), "part.stl: vertex 4 has a NaN or infinite coordinate");
}

TEST(TriangleMesh, AnIndexOutOfRangeNamesTheTriangleAndTheVertex) {
    TriangleMesh m = tetrahedron();
    m.triangles[2] = {0, 4, 2};  // 4 == vertices.size(): one past the end
    EXPECT_EQ(invalid(m), "part.stl: triangle 2 uses vertex 4 but there are only 4");
    m.triangles[2] = {0, 3, 2};
    m.triangles[3] = {1, 2, 0xffffffffu};
    EXPECT_EQ(invalid(m), "part.stl: triangle 3 uses vertex 4294967295 but there are only 4");
}

TEST(TriangleMesh, RequireAreaRefusesPointsAndDegenerateTriangles) {
    EXPECT_EQ(no_area(tetrahedron()), "");
    // All used corners at one point ("no size"); the unused far vertex does not count.
    TriangleMesh point;
    point.vertices = {Vec3(1, 2, 3), Vec3(1, 2, 3), Vec3(100, 0, 0)};
    point.triangles = {{0, 1, 0}, {1, 0, 1}};
    const std::string p = no_area(point, "scan.ply");
    EXPECT_TRUE(starts_with(p, "scan.ply: ")) << p;
    EXPECT_NE(p.find("no size"), std::string::npos) << p;
    // Collinear corners and repeated corners: a size but no area.
    TriangleMesh line;
    line.vertices = {Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(3, 3, 3), Vec3(2, 2, 2)};
    line.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 1, 3}};
    const std::string l = no_area(line, "scan.ply");
    EXPECT_TRUE(starts_with(l, "scan.ply: ")) << l;
    EXPECT_NE(l.find("no area"), std::string::npos) << l;
    // No triangles at all: no size.
    EXPECT_NE(no_area(TriangleMesh{}).find("no size"), std::string::npos);
}

TEST(TriangleMesh, RequireAreaIsRelativeToTheMeshSize) {
    // A needle triangle of longest side 1 and area 0.5 h: refused below 1e-12, taken above.
    auto needle = [](double h) {
        TriangleMesh m;
        m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, h, 0)};
        m.triangles = {{0, 1, 2}};
        return m;
    };
    EXPECT_NE(no_area(needle(1e-13)).find("no area"), std::string::npos);
    EXPECT_EQ(no_area(needle(1e-11)), "");
    // Scale does not matter: the unit tetrahedron shrunk by 1e-9 or grown by 1e9 has area.
    for (const double s : {1e-9, 1e9}) {
        TriangleMesh m = tetrahedron();
        for (auto& v : m.vertices) v *= s;
        EXPECT_EQ(no_area(m), "") << s;
    }
}

TEST(TriangleMesh, BoundsCoverOnlyTheVerticesTrianglesUse) {
    TriangleMesh m = tetrahedron();
    for (auto& v : m.vertices) v = 2.0 * v + Vec3(-1, 3, 0.5);
    m.vertices.push_back(Vec3(-50, 50, 50));  // unused
    Vec3 lo, hi;
    mesh_bounds(m, lo, hi);
    EXPECT_EQ(lo, Vec3(-1, 3, 0.5));
    EXPECT_EQ(hi, Vec3(1, 5, 2.5));
    const TriangleMesh box = test::box_mesh(Vec3(-1, -2, -3), Vec3(4, 5, 6), 3);
    mesh_bounds(box, lo, hi);
    EXPECT_EQ(lo, Vec3(-1, -2, -3));
    EXPECT_EQ(hi, Vec3(4, 5, 6));
    // No triangles: an empty box (lo above hi on every axis).
    m.triangles.clear();
    mesh_bounds(m, lo, hi);
    EXPECT_TRUE((lo.array() > hi.array()).all()) << lo.transpose() << " / " << hi.transpose();
}

TEST(TriangleMesh, AreaIsTheSumOfTriangleAreas) {
    // Unit right tetrahedron: three right triangles of 1/2 and an equilateral one of side sqrt 2.
    EXPECT_NEAR(mesh_area(tetrahedron()), 1.5 + std::sqrt(3.0) / 2, 1e-15);
    // The box [0,1]x[0,2]x[0,3]: 2 (1*2 + 2*3 + 1*3) = 22, whatever the subdivision.
    for (const int n : {1, 3, 7}) EXPECT_NEAR(mesh_area(test::box_mesh(Vec3(0, 0, 0), Vec3(1, 2, 3), n)), 22.0, 1e-12);
    // Orientation does not matter; degenerate triangles add nothing; unused vertices neither.
    TriangleMesh m = tetrahedron();
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
    m.vertices.push_back(Vec3(7, 7, 7));
    m.triangles.push_back({0, 0, 1});
    m.triangles.push_back({0, 1, 1});
    EXPECT_NEAR(mesh_area(m), 1.5 + std::sqrt(3.0) / 2, 1e-15);
    EXPECT_EQ(mesh_area(TriangleMesh{}), 0.0);
    // A UV sphere's area, summed directly with Heron's formula.
    const TriangleMesh s = test::uv_sphere(Vec3(1, 2, 3), 2.0, 12, 24);
    double heron = 0;
    for (const auto& t : s.triangles) {
        const double a = (s.vertices[t[1]] - s.vertices[t[0]]).norm(), b = (s.vertices[t[2]] - s.vertices[t[1]]).norm(),
                     c = (s.vertices[t[0]] - s.vertices[t[2]]).norm(), h = (a + b + c) / 2;
        heron += std::sqrt(std::max(0.0, h * (h - a) * (h - b) * (h - c)));
    }
    EXPECT_NEAR(mesh_area(s), heron, 1e-9 * heron);
    EXPECT_LT(mesh_area(s), 4 * M_PI * 4.0);  // inscribed: a little below the sphere's
    EXPECT_GT(mesh_area(s), 0.97 * 4 * M_PI * 4.0);
}

}  // namespace
}  // namespace uos
