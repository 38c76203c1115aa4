// Mesh topology (uos/core/mesh_topology.h): closed or open, border edges and parts of
// hand-built soups with known answers, outward vertex normals whatever the face order, and
// require_closed_mesh naming the mesh and its border.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_shapes.h"
#include "test_support.h"
#include "uos/core/error.h"
#include "uos/core/mesh_topology.h"
#include "uos/io/mesh_io.h"

namespace uos {
namespace {

/// The regular tetrahedron of corners (+-1, +-1, +-1) with an even number of minus signs,
/// outward faces: by symmetry each vertex normal points from the origin to its vertex.
TriangleMesh tetrahedron(const Vec3& offset = Vec3::Zero()) {
    TriangleMesh m;
    m.vertices = {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)};
    for (auto& v : m.vertices) v += offset;
    m.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
    return m;
}

/// The cube [0, 1]^3 as 8 vertices and 12 outward triangles (two per face, face by face).
TriangleMesh cube() {
    TriangleMesh m;
    for (int i = 0; i < 8; ++i) m.vertices.push_back(Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
    // Each face as a quad a b c d counter-clockwise seen from outside.
    const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
        m.triangles.push_back({q[0], q[1], q[2]});
        m.triangles.push_back({q[0], q[2], q[3]});
    }
    return m;
}

void expect_topology(const TriangleMesh& m, bool polygon_mesh, bool closed, std::size_t components,
                     std::size_t border_edges) {
    const MeshTopology t = mesh_topology(m);
    EXPECT_EQ(t.is_polygon_mesh, polygon_mesh);
    EXPECT_EQ(t.closed, closed);
    EXPECT_EQ(t.components, components);
    EXPECT_EQ(t.border_edges, border_edges);
}

TEST(MeshTopology, ClosedSolids) {
    ASSERT_GT(test::signed_volume(tetrahedron()), 0);
    ASSERT_NEAR(test::signed_volume(cube()), 1.0, 1e-15);
    expect_topology(tetrahedron(), true, true, 1, 0);
    expect_topology(cube(), true, true, 1, 0);
}

TEST(MeshTopology, PartsAreJoinedByVertexIndicesNotPositions) {
    // test::box_mesh gives each face its own vertices: a closed surface to the eye, but six
    // n x n sheets to the topology, each with a border of 4 n edges.
    expect_topology(test::box_mesh(Vec3(-1, -1, -1), Vec3(1, 2, 3), 3), true, false, 6, 6 * 12);
}

TEST(MeshTopology, ACubeWithOneFaceRemovedHasFourBorderEdges) {
    TriangleMesh open = cube();
    open.triangles.resize(10);  // the last face (x = 1) gone
    expect_topology(open, true, false, 1, 4);
    // One triangle removed instead: its three edges are the border.
    TriangleMesh notch = cube();
    notch.triangles.pop_back();
    expect_topology(notch, true, false, 1, 3);
    // A single triangle; an n x n sheet (border 4 n).
    TriangleMesh one;
    one.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
    one.triangles = {{0, 1, 2}};
    expect_topology(one, true, false, 1, 3);
    expect_topology(test::square_sheet(1.0, 5), true, false, 1, 20);
}

TEST(MeshTopology, DisjointPartsAreCountedAndAPartTouchingAtOneVertexIsItsOwn) {
    expect_topology(test::combined(tetrahedron(), tetrahedron(Vec3(5, 0, 0))), true, true, 2, 0);
    expect_topology(test::combined(test::combined(tetrahedron(), cube()), tetrahedron(Vec3(0, 0, 9))), true, true,
                    3, 0);
    // Two tetrahedra sharing only the vertex (1, 1, 1) (the second is the first reflected
    // through it): CGAL duplicates that non-manifold vertex, and the parts (joined through
    // edges) stay two.
    TriangleMesh second = tetrahedron();
    for (auto& v : second.vertices) v = Vec3(2, 2, 2) - v;
    for (auto& t : second.triangles) std::swap(t[1], t[2]);  // the reflection flipped them
    ASSERT_EQ(second.vertices[0], Vec3(1, 1, 1));
    TriangleMesh bowtie = test::combined(tetrahedron(), second);
    for (std::size_t t = 4; t < bowtie.triangles.size(); ++t)
        for (auto& v : bowtie.triangles[t])
            if (v == 4) v = 0;  // the shared vertex itself, not a copy of it
    ASSERT_GT(test::signed_volume(bowtie), 0);
    expect_topology(bowtie, true, true, 2, 0);
}

TEST(MeshTopology, FlippedFacesAreReorientedAndCountNoBorder) {
    // One face flipped: its edges run the same way as its neighbours', which CGAL reorients.
    TriangleMesh m = tetrahedron();
    std::swap(m.triangles[2][1], m.triangles[2][2]);
    expect_topology(m, true, true, 1, 0);
    TriangleMesh c = cube();
    std::swap(c.triangles[5][1], c.triangles[5][2]);
    std::swap(c.triangles[8][1], c.triangles[8][2]);
    expect_topology(c, true, true, 1, 0);
    // A shuffled soup (every triangle its own vertices, half flipped) is no closed mesh:
    // nothing welds the copies, so every edge is a border.
    expect_topology(test::shuffled_flipped_soup(cube(), 3), true, false, 12, 36);
}

TEST(MeshTopology, ThreeTrianglesOnOneEdgeAreSplitIntoManifoldParts) {
    // The edge (0, 1) is shared by three triangles: no manifold mesh has that. CGAL's
    // orient_polygon_soup gives each triangle its own copy of the edge and of its two ends:
    // three separate triangles of three border edges each.
    TriangleMesh m;
    m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1, 0), Vec3(0.5, -1, 0), Vec3(0.5, 0, 1)};
    m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    expect_topology(m, true, false, 3, 9);
    // With a fourth triangle on the edge, still every one apart.
    m.vertices.push_back(Vec3(0.5, 0, -1));
    m.triangles.push_back({1, 0, 5});
    expect_topology(m, true, false, 4, 12);
}

TEST(MeshTopology, DegenerateFacesAndUnusedVerticesAreLeftOut) {
    TriangleMesh m = tetrahedron();
    m.vertices.push_back(Vec3(9, 9, 9));  // no face uses it
    m.triangles.push_back({0, 0, 1});     // repeats a vertex
    expect_topology(m, true, true, 1, 0);
    // Nothing left: no polygon mesh, never a throw.
    TriangleMesh none;
    none.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
    none.triangles = {{0, 0, 1}, {1, 1, 1}};
    expect_topology(none, false, false, 0, 0);
    expect_topology(TriangleMesh{}, false, false, 0, 0);
}

TEST(MeshTopology, CgalKnotIsClosedAndOnePart) {
    const TriangleMesh knot = read_mesh(test::cgal_mesh("knot1.off"));
    ASSERT_GT(knot.triangles.size(), 100u);
    expect_topology(knot, true, true, 1, 0);
    EXPECT_NO_THROW(require_closed_mesh(knot, "knot1.off"));
}

TEST(MeshTopology, VertexNormalsPointOutwardWhateverTheFaceOrder) {
    TriangleMesh inward = tetrahedron(), one_flipped = tetrahedron();
    for (auto& t : inward.triangles) std::swap(t[1], t[2]);
    std::swap(one_flipped.triangles[1][1], one_flipped.triangles[1][2]);
    ASSERT_LT(test::signed_volume(inward), 0);
    for (const TriangleMesh& m : {tetrahedron(), inward, one_flipped}) {
        const OrientedPoints p = outward_vertex_normals(m);
        EXPECT_TRUE(p.closed);
        ASSERT_EQ(p.points.size(), 4u);
        ASSERT_EQ(p.directions.size(), 4u);
        for (std::size_t i = 0; i < 4; ++i) {
            EXPECT_NEAR(p.directions[i].norm(), 1.0, 1e-12);
            // By symmetry the normal at a corner is the corner's direction from the centre.
            EXPECT_NEAR((p.directions[i] - p.points[i].normalized()).norm(), 0.0, 1e-12)
                << p.points[i].transpose() << " -> " << p.directions[i].transpose();
        }
    }
    // Every corner of the tetrahedron comes out once.
    const OrientedPoints p = outward_vertex_normals(tetrahedron());
    for (const Vec3& v : tetrahedron().vertices)
        EXPECT_EQ(std::count(p.points.begin(), p.points.end(), v), 1) << v.transpose();
}

TEST(MeshTopology, VertexNormalsOfAnOpenMeshDropUnusedVertices) {
    // A flat 2 x 2 sheet (9 vertices) plus a vertex no triangle uses: 9 points, all normals +z
    // (counter-clockwise from above), and not closed.
    TriangleMesh sheet = test::square_sheet(1.0, 2);
    sheet.vertices.push_back(Vec3(0, 0, 5));
    const OrientedPoints p = outward_vertex_normals(sheet);
    EXPECT_FALSE(p.closed);
    ASSERT_EQ(p.points.size(), 9u);
    ASSERT_EQ(p.directions.size(), 9u);
    for (std::size_t i = 0; i < 9; ++i) {
        EXPECT_EQ(p.points[i].z(), 0.0);
        EXPECT_NEAR((p.directions[i] - Vec3(0, 0, 1)).norm(), 0.0, 1e-12) << p.directions[i].transpose();
    }
    const OrientedPoints none = outward_vertex_normals(TriangleMesh{});
    EXPECT_TRUE(none.points.empty());
    EXPECT_FALSE(none.closed);
}

TEST(MeshTopology, RequireClosedMeshNamesTheMeshAndItsBorder) {
    EXPECT_NO_THROW(require_closed_mesh(cube(), "cube.stl"));
    TriangleMesh open = cube();
    open.triangles.resize(10);
    try {
        require_closed_mesh(open, "cube.stl");
        ADD_FAILURE() << "an open cube was taken as closed";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  "cube.stl: the mesh is not closed (4 border edges), so it bounds no definite solid");
    }
    try {
        require_closed_mesh(test::square_sheet(1.0, 5), "sheet");
        ADD_FAILURE() << "a sheet was taken as closed";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("sheet: the mesh is not closed (20 border edges)"), std::string::npos)
            << e.what();
    }
    TriangleMesh flat = cube();  // every face degenerate: not "0 border edges"
    for (auto& t : flat.triangles) t[2] = t[1];
    try {
        require_closed_mesh(flat, "flat.stl");
        ADD_FAILURE() << "a mesh without faces was taken as closed";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), "flat.stl: the mesh has no face with three distinct corners, so it bounds no solid");
    }
}

}  // namespace
}  // namespace uos
