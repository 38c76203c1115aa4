// detail::read_stl_mesh (native/src/io/stl_reader.cpp): ascii STL (keywords in any case, any
// number of solids, a facet of more than three corners fanned) and binary STL (even when its
// header starts with "solid"); equal corners, bit for bit with -0 as 0, merged into one vertex
// in the order they first come. A bad file is an Error naming the file and the line, facet or
// triangle.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "io/mesh_file_readers.h"
#include "io/mesh_reader_checks.h"
#include "test_files.h"
#include "uos/core/error.h"

namespace uos {
namespace {

namespace fs = std::filesystem;
using test::expect_mesh;
using test::Triangles;

using test::TempDir;  // a fresh folder per test

void expect_error(const std::string& path, const std::string& prefix, const std::string& part) {
    test::expect_read_error(detail::read_stl_mesh, path, prefix, part);
}

using Corner = std::array<float, 3>;
using Facet = std::array<Corner, 3>;

/// A binary STL of @p facets (the header starting with @p header; normals 0, attribute 0),
/// in the little-endian layout the format fixes (the reader copies the bytes as they are,
/// which on a little-endian host is that).
std::string binary_stl(const std::vector<Facet>& facets, const std::string& header = "binary by hand") {
    std::string bytes = header.substr(0, 80);
    bytes.resize(80, ' ');
    const std::uint32_t n = std::uint32_t(facets.size());
    bytes.append(reinterpret_cast<const char*>(&n), 4);
    for (const Facet& f : facets) {
        const float normal[3] = {0, 0, 0};
        bytes.append(reinterpret_cast<const char*>(normal), 12);
        for (const Corner& c : f) bytes.append(reinterpret_cast<const char*>(c.data()), 12);
        bytes.append(2, '\0');
    }
    return bytes;
}

// A tetrahedron as four facets: twelve corners, four positions.
const std::vector<Facet> kTetFacets{{{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}}},
                                    {{{0, 0, 0}, {1, 0, 0}, {0, 0, 1}}},
                                    {{{0, 0, 0}, {0, 0, 1}, {0, 1, 0}}},
                                    {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}};
// The vertices in the order the corners first come, and the facets by them.
const std::vector<Vec3> kTetVertices{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}};
const Triangles kTetTriangles{{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {2, 1, 3}};

const char* kAsciiTet =
    "solid tetrahedron made by hand\n"
    "  facet normal 0 0 -1\n    outer loop\n      vertex 0 0 0\n      vertex 0 1 0\n      vertex 1 0 0\n"
    "    endloop\n  endfacet\n"
    "  facet normal 0 -1 0\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n      vertex 0 0 1\n"
    "    endloop\n  endfacet\n"
    "  facet normal -1 0 0\n    outer loop\n      vertex 0 0 0\n      vertex 0 0 1\n      vertex 0 1 0\n"
    "    endloop\n  endfacet\n"
    "  facet normal 0.57735 0.57735 0.57735\n    outer loop\n      vertex 1 0 0\n      vertex 0 1 0\n"
    "      vertex 0 0 1\n    endloop\n  endfacet\n"
    "endsolid tetrahedron made by hand\n";

TEST(StlReader, AsciiCornersAreMergedInTheOrderTheyCome) {
    const TempDir dir;
    expect_mesh(detail::read_stl_mesh(dir.write("tet.stl", kAsciiTet)), kTetVertices, kTetTriangles);
    // Keywords in any case, words across lines or on one, -0 as 0, exponents, no solid name,
    // windows line ends.
    const std::string odd = dir.write(
        "odd.stl",
        "SOLID\r\nFacet Normal 0 0 -1 Outer Loop\r\nVERTEX -0 0 0 vertex 0 1e0 0\r\nvertex 1 0 -0.0\r\n"
        "EndLoop EndFacet\r\nfacet normal 0 -1 0 outer loop vertex 0 0 0 vertex 1 0 0 vertex 0 0 1 endloop endfacet\r\n"
        "facet\nnormal\n-1\n0\n0\nouter\nloop\nvertex\n0\n0\n0\nvertex 0 0 1\nvertex 0 1 0\nendloop\nendfacet\n"
        "facet normal 0 0 0 outer loop vertex 10e-1 0 0 vertex 0 0.1e1 0 vertex 0 0 +1 endloop endfacet\n"
        "EndSolid\r\n");
    expect_mesh(detail::read_stl_mesh(odd), kTetVertices, kTetTriangles);
    // Close but not equal positions stay apart: 6 corners at 5 positions.
    const std::string near = dir.write(
        "near.stl",
        "solid\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\nendloop\nendfacet\n"
        "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1.0000000000000002 0 0\nvertex 0 0 1\nendloop\nendfacet\n"
        "endsolid\n");
    expect_mesh(detail::read_stl_mesh(near), {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1.0000000000000002, 0, 0}, {0, 0, 1}},
                {{0, 1, 2}, {0, 3, 4}});
}

TEST(StlReader, AsciiNormalsAreNotReadSoNanNormalsDo) {
    // Exporters write NaN normals for degenerate facets; the normal is not used (binary STL
    // ignores it too), so the facets read as their corners say.
    const TempDir dir;
    std::string nan_normals = kAsciiTet;
    for (const char* n : {"0 0 -1", "0 -1 0", "-1 0 0", "0.57735 0.57735 0.57735"}) {
        const auto at = nan_normals.find(std::string("normal ") + n);
        ASSERT_NE(at, std::string::npos) << n;
        nan_normals.replace(at, 7 + std::strlen(n), "normal nan NaN -nan");
    }
    expect_mesh(detail::read_stl_mesh(dir.write("nan.stl", nan_normals)), kTetVertices, kTetTriangles);
    // Three components, no more and no fewer, before 'outer'.
    expect_error(dir.write("short.stl", "solid s\nfacet normal 0 0\nouter loop\n"), "line 2: ",
                 "the facet's normal has 2 components, not 3");
    expect_error(dir.write("long.stl", "solid s\nfacet normal 0 0 1 1\nouter loop\n"), "line 2: ",
                 "'outer' expected after the facet's normal, not '1'");
}

TEST(StlReader, AsciiPolygonFacetsAreFannedAndSolidsFollowEachOther) {
    const TempDir dir;
    // A square as one facet of four corners, then a second solid holding a pentagon that
    // shares two of the square's corners.
    const std::string p = dir.write(
        "two_solids.stl",
        "solid square\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nendsolid square\n\n"
        "solid pentagon\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 2 0 0\nvertex 2.5 1 0\nvertex 1.5 2 0\n"
        "vertex 1 1 0\nendloop\nendfacet\nendsolid pentagon\n");
    expect_mesh(detail::read_stl_mesh(p),
                {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2.5, 1, 0}, {1.5, 2, 0}},
                {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 6}, {1, 6, 2}});
}

TEST(StlReader, BinaryCornersAreMergedInTheOrderTheyCome) {
    const TempDir dir;
    const std::string plain = dir.write("tet.stl", binary_stl(kTetFacets));
    ASSERT_EQ(fs::file_size(plain), 84u + 4u * 50u);
    expect_mesh(detail::read_stl_mesh(plain), kTetVertices, kTetTriangles);
    // A header starting with "solid", as many exporters write it: still binary.
    const std::string solid = dir.write("solid.stl", binary_stl(kTetFacets, "solid exported by a CAD tool"));
    expect_mesh(detail::read_stl_mesh(solid), kTetVertices, kTetTriangles);
    // -0 is 0; the next float after 1 is another vertex.
    std::vector<Facet> f = kTetFacets;
    f[1][0] = {-0.f, 0.f, -0.f};
    f[3][0] = {std::nextafter(1.f, 2.f), 0.f, 0.f};
    std::vector<Vec3> v = kTetVertices;
    v.emplace_back(double(std::nextafter(1.f, 2.f)), 0, 0);
    expect_mesh(detail::read_stl_mesh(dir.write("near.stl", binary_stl(f))), v,
                {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {4, 1, 3}});
}

TEST(StlReader, BadAsciiFilesNameTheFileAndTheLine) {
    const TempDir dir;
    const std::string start = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n";  // 4 lines
    for (const char* word : {"nan", "inf", "-inf", "1e99999", "0x1"}) {
        SCOPED_TRACE(word);
        expect_error(dir.write("value.stl", start + "vertex 1 " + word + " 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n"),
                     "line 5: ", "'" + std::string(word) + "' is not a finite number");
    }
    // A facet of two corners: the facet's line.
    expect_error(dir.write("two.stl", "solid s\n\nfacet normal 0 0 1\nouter loop\n"
                                      "vertex 0 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n"),
                 "line 3: ", "a face needs at least 3 corners, this one has 2");
    // Anything after endsolid but another solid: refused where it is.
    expect_error(dir.write("after.stl", std::string(kAsciiTet) + "\n garbage here\n"), "line 32: ",
                 "'solid' expected, not 'garbage'");
    expect_error(dir.write("not_solid.stl", "solid s\nendsolid\nsolid t\nendsolid t\nfacet normal 0 0 1\n"), "line 5: ",
                 "'solid' expected, not 'facet'");
    // Structure: each keyword where it belongs, and the file does not end early.
    expect_error(dir.write("no_endsolid.stl", start + "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"), "",
                 "the file ends before 'endsolid'");
    expect_error(dir.write("no_facet.stl", "solid s\n  vertex 0 0 0\n"), "line 2: ",
                 "'facet' or 'endsolid' expected, not 'vertex'");
    expect_error(dir.write("no_normal.stl", "solid s\nfacet outer loop\n"), "line 2: ", "'normal' expected, not 'outer'");
    expect_error(dir.write("no_loop.stl", "solid s\nfacet normal 0 0 1\nouter\nvertex 0 0 0\n"), "line 4: ",
                 "'loop' expected, not 'vertex'");
    expect_error(dir.write("no_vertex.stl", start + "vertices 1 0 0\n"), "line 5: ",
                 "'vertex' or 'endloop' expected, not 'vertices'");
    expect_error(dir.write("no_endfacet.stl", start + "vertex 1 0 0\nvertex 0 1 0\nendloop\nfacet\n"), "line 8: ",
                 "'endfacet' expected, not 'facet'");
    expect_error(dir.write("inside.stl", start + "vertex 1 0"), "", "the file ends inside a facet");
    expect_error(dir.write("inside2.stl", start), "", "the file ends inside a facet");
    expect_error(dir.write("endloop.stl", start + "vertex 1 0 0\nvertex 0 1 0\nendloop\n"), "",
                 "the file ends where 'endfacet' should be");
}

TEST(StlReader, BadBinaryFilesNameTheFileAndTheTriangle) {
    const TempDir dir;
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                      -std::numeric_limits<float>::infinity()}) {
        std::vector<Facet> f = kTetFacets;
        f[2][1][2] = bad;
        expect_error(dir.write("bad.stl", binary_stl(f)), "triangle 2 has a NaN or infinite coordinate", "");
    }
    // A size that is not 84 + 50 * count: truncated, or with bytes after the last triangle.
    const std::string bytes = binary_stl(kTetFacets);
    expect_error(dir.write("cut.stl", bytes.substr(0, bytes.size() - 1)), "",
                 "not an STL file: a binary STL of 4 triangles is 284 bytes, this file is 283");
    expect_error(dir.write("long.stl", bytes + "xy"), "",
                 "not an STL file: a binary STL of 4 triangles is 284 bytes, this file is 286");
    expect_error(dir.write("short.stl", std::string(83, '\x01')), "", "not an STL file (too short for a binary STL");
    expect_error(dir.write("empty.stl", ""), "", "not an STL file (too short");
    expect_error((dir.path / "absent.stl").string(), "", "cannot open");
}

}  // namespace
}  // namespace uos
