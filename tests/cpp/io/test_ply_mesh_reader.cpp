// detail::read_ply_mesh (native/src/io/ply_mesh_reader.cpp): the vertex x, y, z and the face
// vertex_indices (or vertex_index) lists of a PLY file, ascii or binary of either byte order,
// of any numeric types, among other properties and elements; polygons fanned. A bad file is an
// Error naming the file and the line (ascii), element or face.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "io/mesh_file_readers.h"
#include "io/mesh_reader_checks.h"
#include "io/ply_test_values.h"
#include "test_files.h"
#include "uos/core/error.h"

namespace uos {
namespace {

namespace fs = std::filesystem;
using test::expect_mesh;
using test::Triangles;

using test::TempDir;  // a fresh folder per test

void expect_error(const std::string& path, const std::string& prefix, const std::string& part) {
    test::expect_read_error(detail::read_ply_mesh, path, prefix, part);
}

using test::put;

/// How a test file is laid out.
struct Layout {
    std::string format = "ascii";  ///< or binary_little_endian, binary_big_endian
    std::array<std::string, 3> xyz{"float", "float", "float"};
    std::string count_type = "uchar", index_type = "int";
    std::string vertex_element = "vertex", face_element = "face", list = "vertex_indices";
    bool extras = false;  ///< other properties around x, y, z and the list, other elements around
};

const auto value = test::ply_value;

/// A PLY file of @p vertices and @p faces laid out as @p l says.
std::string ply_file(const Layout& l, const std::vector<Vec3>& vertices, const std::vector<std::vector<double>>& faces) {
    std::string h = "ply\nformat " + l.format + " 1.0\ncomment written by the test\n";
    if (l.extras) h += "element material 2\nproperty uchar red\nproperty list ushort float weights\n";
    h += "element " + l.vertex_element + " " + std::to_string(vertices.size()) + "\n";
    if (l.extras) h += "property double nx\n";
    for (int k = 0; k < 3; ++k) h += "property " + l.xyz[std::size_t(k)] + " " + "xyz"[k] + "\n";
    if (l.extras) h += "property uchar alpha\n";
    h += "element " + l.face_element + " " + std::to_string(faces.size()) + "\n";
    if (l.extras) h += "property int flags\n";
    h += "property list " + l.count_type + " " + l.index_type + " " + l.list + "\n";
    if (l.extras) h += "property list uchar float texcoord\nelement edge 1\nproperty int vertex1\nproperty int vertex2\n";
    h += "end_header\n";
    const bool ascii = l.format == "ascii";
    const auto end_line = [&] {
        if (ascii) h += "\n";
    };
    if (l.extras)
        for (int m = 0; m < 2; ++m) {
            value(h, "uchar", 7 + m, l.format);
            value(h, "ushort", 2, l.format);
            value(h, "float", 0.5, l.format);
            value(h, "float", 0.25, l.format);
            end_line();
        }
    for (const Vec3& v : vertices) {
        if (l.extras) value(h, "double", 0.125, l.format);
        for (int k = 0; k < 3; ++k) value(h, l.xyz[std::size_t(k)], v[k], l.format);
        if (l.extras) value(h, "uchar", 255, l.format);
        end_line();
    }
    for (const auto& f : faces) {
        if (l.extras) value(h, "int", -9, l.format);
        value(h, l.count_type, double(f.size()), l.format);
        for (double c : f) value(h, l.index_type, c, l.format);
        if (l.extras) {
            value(h, "uchar", 4, l.format);
            for (int k = 0; k < 4; ++k) value(h, "float", 0.5 * k, l.format);
        }
        end_line();
    }
    if (l.extras) {
        value(h, "int", 0, l.format);
        value(h, "int", 1, l.format);
        end_line();
    }
    return h;
}

// A pyramid on a pentagon, in whole numbers (so that every numeric type holds them).
const std::vector<Vec3> kPyramidVertices{{0, 0, 0}, {2, 0, 0}, {3, 2, 0}, {1, 3, 0}, {-1, 2, 0}, {1, 1, 4}};
const std::vector<std::vector<double>> kPyramidFaces{{4, 3, 2, 1, 0}, {0, 1, 5}, {1, 2, 5}, {2, 3, 5}, {3, 4, 5}, {4, 0, 5}};
using test::kPyramidTriangles;

// A tetrahedron in ascii: the header is lines 1-9, the vertices 10-13, the faces 14-17.
const std::string kTetHeader =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
using test::kTetVertexLines;
using test::kTetFaceLines;

TEST(PlyMeshReader, AsciiCubeOfQuadsIsFanned) {
    const TempDir dir;
    const std::string cube = dir.write("cube.ply",
                                       "ply\nformat ascii 1.0\ncomment a unit cube\nelement vertex 8\n"
                                       "property float x\nproperty float y\nproperty float z\nelement face 6\n"
                                       "property list uchar int vertex_indices\nend_header\n"
                                       "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                                       "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n");
    expect_mesh(detail::read_ply_mesh(cube),
                test::kCubeVertices, test::kCubeTriangles);
    // A float property holds a float: 0.1 is read as the float nearest it, a double as written.
    const std::string values = dir.write("values.ply",
                                         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                         "property double y\nproperty float z\nelement face 1\n"
                                         "property list uchar int vertex_indices\nend_header\n"
                                         "0.1 0.1 -2.5e-3\n1 0 0\n0 1 0\n3 0 1 2\n");
    expect_mesh(detail::read_ply_mesh(values), {{double(float(0.1)), 0.1, double(float(-2.5e-3))}, {1, 0, 0}, {0, 1, 0}},
                {{0, 1, 2}});
}

TEST(PlyMeshReader, EveryFormatAndTypeReadsThePyramidAlike) {
    const TempDir dir;
    std::vector<std::pair<std::string, Layout>> cases;
    for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
        Layout l;
        l.format = format;
        cases.push_back({std::string(format) + ", float, uchar/int", l});
        l.xyz = {"double", "short", "int"};
        l.count_type = "int";
        l.index_type = "uint";
        cases.push_back({std::string(format) + ", double/short/int, int/uint", l});
        l.xyz = {"char", "float64", "float32"};
        l.count_type = "ushort";
        l.index_type = "ushort";
        cases.push_back({std::string(format) + ", char/float64/float32, ushort/ushort", l});
        l.xyz = {"int8", "int16", "int32"};
        l.count_type = "uint8";
        l.index_type = "uint32";
        cases.push_back({std::string(format) + ", int8/int16/int32, uint8/uint32", l});
        l = Layout();
        l.format = format;
        l.count_type = "uint";
        l.index_type = "float";  // whole numbers as floats
        l.extras = true;
        cases.push_back({std::string(format) + ", other properties and elements, float indices", l});
        l = Layout();
        l.format = format;
        l.vertex_element = "vertices";
        l.face_element = "faces";
        l.list = "vertex_index";
        l.count_type = "char";
        l.index_type = "short";
        cases.push_back({std::string(format) + ", vertices/faces/vertex_index, char/short", l});
    }
    int k = 0;
    for (const auto& [name, layout] : cases) {
        SCOPED_TRACE(name);
        const std::string p = dir.write("case" + std::to_string(k++) + ".ply", ply_file(layout, kPyramidVertices, kPyramidFaces));
        expect_mesh(detail::read_ply_mesh(p), kPyramidVertices, kPyramidTriangles);
    }
    // The two byte orders of one layout differ in their bytes (the check above is not vacuous).
    Layout le, be;
    le.format = "binary_little_endian";
    be.format = "binary_big_endian";
    const std::string a = ply_file(le, kPyramidVertices, kPyramidFaces), b = ply_file(be, kPyramidVertices, kPyramidFaces);
    EXPECT_NE(a.substr(a.find("end_header")), b.substr(b.find("end_header")));
}

TEST(PlyMeshReader, BadFacesNameTheFileAndTheFace) {
    const TempDir dir;
    expect_error(dir.write("range.ply", kTetHeader + kTetVertexLines + "3 0 2 1\n3 0 1 4\n3 0 3 2\n3 1 2 3\n"),
                 "face 1: ", "the face uses vertex 4 but there are 4 vertices");
    expect_error(dir.write("two.ply", kTetHeader + kTetVertexLines + "3 0 2 1\n3 0 1 3\n2 0 3\n3 1 2 3\n"), "face 2: ",
                 "a face needs at least 3 corners, this one has 2");
    expect_error(dir.write("zero.ply", kTetHeader + kTetVertexLines + "3 0 2 1\n3 0 1 3\n3 0 3 2\n0\n"), "face 3: ",
                 "a face needs at least 3 corners, this one has 0");
    expect_error(dir.write("negative.ply", kTetHeader + kTetVertexLines + "3 0 -1 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"),
                 "face 0: the vertex index -1", "is not a whole number in range");
    // Indices stored as floats must be whole.
    Layout f;
    f.index_type = "float";
    for (const char* format : {"ascii", "binary_big_endian"}) {
        f.format = format;
        expect_error(dir.write(std::string("fraction_") + format + ".ply",
                               ply_file(f, kPyramidVertices, {{0, 1, 5}, {1, 2.5, 5}})),
                     "face 1: the vertex index 2.5", "is not a whole number in range");
    }
    // Binary: a negative index of a signed type, a corner out of range, a negative list count.
    Layout b;
    b.format = "binary_little_endian";
    expect_error(dir.write("negative_binary.ply", ply_file(b, kPyramidVertices, {{0, 1, 5}, {1, 2, 5}, {2, -3, 5}})),
                 "face 2: the vertex index -3", "is not a whole number in range");
    expect_error(dir.write("range_binary.ply", ply_file(b, kPyramidVertices, {{0, 1, 5}, {1, 6, 5}})), "face 1: ",
                 "the face uses vertex 6 but there are 6 vertices");
    b.count_type = "char";
    std::string bytes = ply_file(b, kPyramidVertices, {{0, 1, 5}, {1, 2, 5}});
    bytes[bytes.size() - 13] = char(-3);  // the second face's count (then three 4-byte indices)
    expect_error(dir.write("negative_count.ply", bytes), "a negative list count in face 1", "");
}

TEST(PlyMeshReader, BadValuesNameTheFileAndTheLineOrElement) {
    const TempDir dir;
    for (const char* word : {"nan", "inf", "-inf", "1e400"}) {
        SCOPED_TRACE(word);
        expect_error(dir.write("value.ply", kTetHeader + "0 0 0\n1 0 0\n0 " + word + " 0\n0 0 1\n" + kTetFaceLines),
                     "line 12: ", "'" + std::string(word) + "' is not a finite number");
    }
    // A float property holds a float: text beyond a float's range is an infinite value.
    expect_error(dir.write("float_range.ply", kTetHeader + "0 0 0\n1 0 0\n0 1 0\n0 0 -1e39\n" + kTetFaceLines), "",
                 "vertex 3 has a NaN or infinite 'z'");
    expect_error(dir.write("index.ply", kTetHeader + kTetVertexLines + "3 0 2 1\n3 0 nan 3\n3 0 3 2\n3 1 2 3\n"),
                 "line 15: ", "'nan' is not a finite number");
    expect_error(dir.write("few.ply", kTetHeader + "0 0 0\n1 0\n0 1 0\n0 0 1\n" + kTetFaceLines), "line 11: ",
                 "too few values for a vertex element");
    expect_error(dir.write("many.ply", kTetHeader + "0 0 0\n1 0 0\n0 1 0 1\n0 0 1\n" + kTetFaceLines), "line 12: ",
                 "more values than the 3 properties of a vertex element (one element per line)");
    expect_error(dir.write("short_list.ply", kTetHeader + kTetVertexLines + "3 0 2 1\n4 0 1 3\n3 0 3 2\n3 1 2 3\n"),
                 "line 15: ", "too few values for a face element");
    expect_error(dir.write("long_list.ply", kTetHeader + kTetVertexLines + "3 0 2 1\n3 0 1 3 2\n3 0 3 2\n3 1 2 3\n"),
                 "line 15: ", "more values than the 1 properties of a face element");
    // Binary: the element and the property.
    Layout b;
    for (const char* format : {"binary_little_endian", "binary_big_endian"}) {
        b.format = format;
        std::vector<Vec3> v = kPyramidVertices;
        v[2].y() = std::numeric_limits<double>::quiet_NaN();
        v[4].z() = std::numeric_limits<double>::infinity();
        expect_error(dir.write(std::string("nan_") + format + ".ply", ply_file(b, v, kPyramidFaces)),
                     "vertex 2 has a NaN or infinite 'y'", "");
    }
}

TEST(PlyMeshReader, CountsMustMatchTheData) {
    const TempDir dir;
    // Ascii: a face line missing, a line too many.
    expect_error(dir.write("few_faces.ply", kTetHeader + kTetVertexLines + "3 0 2 1\n3 0 1 3\n3 0 3 2\n"), "",
                 "the PLY data ends before the 4 face elements the header declares");
    expect_error(dir.write("more_faces.ply", kTetHeader + kTetVertexLines + kTetFaceLines + "\n3 0 1 2\n"), "line 19: ",
                 "data after the elements the header declares");
    // Binary: the last index cut, a byte cut off, bytes after the last face.
    Layout b;
    b.format = "binary_big_endian";
    const std::string bytes = ply_file(b, kPyramidVertices, kPyramidFaces);
    expect_error(dir.write("cut.ply", bytes.substr(0, bytes.size() - 4)), "",
                 "the PLY data ends before the 6 face elements the header declares");
    expect_error(dir.write("cut1.ply", bytes.substr(0, bytes.size() - 1)), "",
                 "the PLY data ends before the 6 face elements the header declares");
    expect_error(dir.write("long.ply", bytes + "abc"), "", "3 bytes after the elements the header declares");
    // Counts the data cannot hold, before anything is read.
    std::string huge = bytes;
    huge.replace(huge.find("element vertex 6"), 16, "element vertex 9999999");
    expect_error(dir.write("huge.ply", huge), "", "the header declares 9999999 vertex elements, more than its");
}

TEST(PlyMeshReader, FilesWithoutAMeshAreRefusedByName) {
    const TempDir dir;
    expect_error(dir.write("no_faces.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                           "property float z\nend_header\n0 0 0\n"),
                 "", "the PLY file has no faces");
    expect_error(dir.write("zero_faces.ply", kTetHeader.substr(0, kTetHeader.find("element face")) +
                                                 "element face 0\nproperty list uchar int vertex_indices\nend_header\n" +
                                                 kTetVertexLines),
                 "", "the PLY file has no faces");
    expect_error(dir.write("other_list.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                             "property float y\nproperty float z\nelement face 1\n"
                                             "property list uchar int corners\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                 "", "the PLY faces have no 'vertex_indices' list");
    expect_error(dir.write("scalar.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                         "property float y\nproperty float z\nelement face 1\n"
                                         "property int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n2\n"),
                 "", "the PLY faces have no 'vertex_indices' list");
    expect_error(dir.write("no_vertex.ply", "ply\nformat ascii 1.0\nelement point 1\nproperty float x\n"
                                            "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                            "0\n3 0 0 0\n"),
                 "", "the PLY file has no vertex element");
    expect_error(dir.write("no_z.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                       "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                       "0 0\n1 0\n0 1\n3 0 1 2\n"),
                 "", "the PLY vertex elements have no 'z' property");
    expect_error(dir.write("off.ply", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "", "not a PLY file");
    // Header lines are named by their number.
    expect_error(dir.write("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float16 x\nend_header\n"),
                 "line 4 of the PLY header: ", "unknown property type 'float16'");
    expect_error(dir.write("list_type.ply", "ply\nformat ascii 1.0\nelement face 1\n"
                                            "property list float int vertex_indices\nend_header\n"),
                 "line 4 of the PLY header: ", "unknown or non-integer list types");
    expect_error(dir.write("format.ply", "ply\nformat binary 1.0\nend_header\n"), "line 2 of the PLY header: ",
                 "unknown format");
    expect_error((dir.path / "absent.ply").string(), "", "no such file");
}

}  // namespace
}  // namespace uos
