// detail::read_obj_mesh (native/src/io/obj_reader.cpp): Wavefront OBJ's v and f (and fo)
// statements; faces as v, v/vt, v//vn or v/vt/vn, counted from 1 or from the last vertex when
// negative; a vertex's w (or colour) not read; statements continued over lines ending in '\';
// every other statement skipped; polygons fanned. A bad file is an Error naming the file and
// the line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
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
    test::expect_read_error(detail::read_obj_mesh, path, prefix, part);
}

using test::kTetVertices;
using test::kTetTriangles;
const std::string kTetVertexLines = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";

TEST(ObjReader, CubeOfQuadsAndPyramidOnAPentagonAreFanned) {
    const TempDir dir;
    const std::string cube = dir.write("cube.obj",
                                       "# a unit cube, one quad per side\nmtllib cube.mtl\no cube\n"
                                       "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                                       "usemtl grey\ns off\n"
                                       "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
    expect_mesh(detail::read_obj_mesh(cube),
                test::kCubeVertices, test::kCubeTriangles);
    const std::string pyramid = dir.write("pyramid.obj",
                                          "v 0 0 0\nv 2 0 0\nv 3 2 0\nv 1 3 0\nv -1 2 0\nv 1.5 1.25 4\n"
                                          "f 5 4 3 2 1\nf 1 2 6\nf 2 3 6\nf 3 4 6\nf 4 5 6\nf 5 1 6\n");
    expect_mesh(detail::read_obj_mesh(pyramid),
                {{0, 0, 0}, {2, 0, 0}, {3, 2, 0}, {1, 3, 0}, {-1, 2, 0}, {1.5, 1.25, 4}},
                test::kPyramidTriangles);
}

TEST(ObjReader, FaceReferenceFormsAndSkippedStatements) {
    const TempDir dir;
    struct Case {
        const char* name;
        std::string text;
    };
    const std::string uv_normals = "vt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nvn 1 0 0\n";
    const std::vector<Case> cases{
        {"v/vt/vn", kTetVertexLines + uv_normals + "f 1/1/1 3/3/1 2/2/1\nf 1/1/2 2/2/2 4/1/2\nf 1/2/1 4/3/1 3/1/1\n"
                                                   "f 2/1/2 3/2/2 4/3/2\n"},
        {"v//vn", kTetVertexLines + uv_normals + "f 1//1 3//1 2//1\nf 1//2 2//2 4//2\nf 1//1 4//1 3//1\nf 2//2 3//2 4//2\n"},
        {"v/vt", kTetVertexLines + uv_normals + "f 1/1 3/2 2/3\nf 1/1 2/2 4/3\nf 1/1 4/2 3/3\nf 2/1 3/2 4/3\n"},
        {"negative, from the last vertex", kTetVertexLines + "f -4 -2 -3\nf -4 -3 -1\nf -4 -1 -2\nf -3 -2 -1\n"},
        {"negative with slashes, and fo", kTetVertexLines + "fo -4/-1 -2/-1 -3/-1\nf -4//-1 -3//-1 -1//-1\n"
                                                            "fo 1 -1 3\nf -3/1/1 3 -1\n"},
        {"w and colours after x, y, z",
         "v 0 0 0 1\nv 1 0 0 0.5\nv 0 1 0 1 0 0\nv 0 0 1 0.2 0.4 0.6\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"},
        {"skipped statements and comments",
         "# by hand\nmtllib x.mtl\ng group one\no object\ns 1\nusemtl m\n" + kTetVertexLines +
             "vp 0.5\nl 1 2\np 3\ncstype bezier\n   \n\tf 1 3 2 # first\nf 1 2 4\n#f 9 9 9\nf 1 4 3\nf 2 3 4\n"},
        {"continued lines", "v 0 0 0\nv \\\n1 0 0\nv 0 1 0\nv 0 0 1\nf 1 \\\n3 \\\n 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"},
        {"windows line ends", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nv 0 0 1\r\nf 1 3 2\r\nf 1 2 \\\r\n4\r\n"
                              "f 1 4 3\r\nf 2 3 4\r\n"},
    };
    int k = 0;
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string p = dir.write("case" + std::to_string(k++) + ".obj", c.text);
        expect_mesh(detail::read_obj_mesh(p), kTetVertices, kTetTriangles);
    }
}

TEST(ObjReader, NegativeReferencesCountFromTheLastVertexSoFar) {
    const TempDir dir;
    // Vertices and faces interleaved: -1 is the vertex just before the face.
    const std::string p = dir.write("interleaved.obj",
                                    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 0 0 1\nf -4 -1 -3\nv 2 2 2\nf -1 -2 -5\n");
    expect_mesh(detail::read_obj_mesh(p), {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {2, 2, 2}},
                {{0, 1, 2}, {0, 3, 1}, {4, 3, 0}});
}

TEST(ObjReader, BadFacesNameTheFileAndTheLine) {
    const TempDir dir;  // the faces start at line 5
    expect_error(dir.write("range.obj", kTetVertexLines + "f 1 3 2\nf 1 2 5\n"), "line 6: ",
                 "'5' refers to vertex 5 but 4 vertices come before this line (OBJ counts from 1)");
    expect_error(dir.write("before.obj", kTetVertexLines + "f -5 1 2\n"), "line 5: ",
                 "'-5' refers to vertex -5 but 4 vertices come before this line");
    // The last vertex and the first from the end are fine; the reference names the whole word.
    expect_error(dir.write("slash.obj", kTetVertexLines + "f 4 -4 5/1/1\n"), "line 5: ",
                 "'5/1/1' refers to vertex 5 but 4 vertices");
    expect_error(dir.write("zero.obj", kTetVertexLines + "f 0 1 2\n"), "line 5: ",
                 "'0' is not a vertex reference (1, 2, ... or -1, -2, ... from the last)");
    expect_error(dir.write("zero_slash.obj", kTetVertexLines + "f 1/1 0/1 2/1\n"), "line 5: ",
                 "'0/1' is not a vertex reference");
    expect_error(dir.write("word.obj", kTetVertexLines + "f 1 2 x\n"), "line 5: ", "'x' is not a vertex reference");
    expect_error(dir.write("no_vertex.obj", kTetVertexLines + "f 1 //2 3\n"), "line 5: ",
                 "'//2' is not a vertex reference");
    expect_error(dir.write("fraction.obj", kTetVertexLines + "f 1 2 3.0\n"), "line 5: ",
                 "'3.0' is not a vertex reference");
    expect_error(dir.write("two.obj", kTetVertexLines + "f 1 3 2\nf 1 2\n"), "line 6: ",
                 "a face needs at least 3 corners, this one has 2");
    expect_error(dir.write("none.obj", kTetVertexLines + "f\n"), "line 5: ",
                 "a face needs at least 3 corners, this one has 0");
    // A continued statement's errors name its first line.
    expect_error(dir.write("continued.obj", kTetVertexLines + "f 1 \\\n2 \\\n9\n"), "line 5: ",
                 "'9' refers to vertex 9 but 4 vertices come before this line");
    expect_error(dir.write("dangling.obj", kTetVertexLines + "f 1 2 3 \\\n"), "",
                 "the last line ends in '\\' (a continuation with nothing after it)");
}

TEST(ObjReader, BadVerticesNameTheFileAndTheLine) {
    const TempDir dir;
    for (const char* word : {"nan", "inf", "-inf", "1e400", "0x1p3"}) {
        SCOPED_TRACE(word);
        expect_error(dir.write("value.obj", "v 0 0 0\nv 1 " + std::string(word) + " 0\n"), "line 2: ",
                     "'" + std::string(word) + "' is not a finite number");
    }
    expect_error(dir.write("xy.obj", "v 0 0 0\n\nv 1 2\n"), "line 3: ", "a vertex needs x, y and z");
    expect_error(dir.write("x.obj", "v 1 # 2 3\n"), "line 1: ", "a vertex needs x, y and z");
    expect_error((dir.path / "absent.obj").string(), "", "cannot open");
}

}  // namespace
}  // namespace uos
