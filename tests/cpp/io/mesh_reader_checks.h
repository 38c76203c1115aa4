// What the mesh-reader tests share: exact comparison of a read mesh, the check that a reader
// refuses a file naming it (and the line or element), and the shapes the text formats write
// (a cube of quads, a pyramid on a pentagon, a tetrahedron) with the triangles their fans give.
#pragma once
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "uos/core/error.h"
#include "uos/core/triangle_mesh.h"

namespace uos::test {

using Triangles = std::vector<std::array<std::uint32_t, 3>>;
using MeshReader = TriangleMesh (*)(const std::string& path);

inline void expect_mesh(const TriangleMesh& m, const std::vector<Vec3>& vertices, const Triangles& triangles) {
    ASSERT_EQ(m.vertices.size(), vertices.size());
    for (std::size_t i = 0; i < vertices.size(); ++i) EXPECT_EQ(m.vertices[i], vertices[i]) << "vertex " << i;
    EXPECT_EQ(m.triangles, triangles);
}

/// @p read(@p path) throws an Error whose message starts with "PATH: " + @p prefix and holds @p part.
inline void expect_read_error(MeshReader read, const std::string& path, const std::string& prefix,
                              const std::string& part) {
    try {
        read(path);
        ADD_FAILURE() << path << " was read";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind(path + ": " + prefix, 0), 0u) << what;
        EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
    }
}

/// The unit cube, one quad per side (0-based corners, each fanned from its first corner).
inline const std::vector<Vec3> kCubeVertices{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                             {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
inline const Triangles kCubeTriangles{{0, 3, 2}, {0, 2, 1}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                      {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
/// A pyramid on the pentagon 4 3 2 1 0 (3 triangles) with five sides.
inline const Triangles kPyramidTriangles{{4, 3, 2}, {4, 2, 1}, {4, 1, 0}, {0, 1, 5},
                                         {1, 2, 5}, {2, 3, 5}, {3, 4, 5}, {4, 0, 5}};
/// A tetrahedron, as the OFF and PLY tests write it (kTetVertexLines, kTetFaceLines).
inline const std::vector<Vec3> kTetVertices{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
inline const Triangles kTetTriangles{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
inline const std::string kTetVertexLines = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
inline const std::string kTetFaceLines = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

}  // namespace uos::test
