// detail::read_off_mesh (native/src/io/off_reader.cpp): ascii OFF with its keyword variants
// ([ST][C][N][4][n]OFF, only the position read), comments, counts on the keyword's line or the
// next, polygons fanned into triangles; a bad file is an Error naming the file and the line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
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
    test::expect_read_error(detail::read_off_mesh, path, prefix, part);
}

using test::kTetVertices;
using test::kTetTriangles;
using test::kTetVertexLines;
using test::kTetFaceLines;

TEST(OffReader, CubeOfQuadsAndPyramidOnAPentagonAreFanned) {
    const TempDir dir;
    const std::string cube = dir.write("cube.off",
                                       "OFF\n# a unit cube, one quad per side\n8 6 12\n\n"
                                       "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                                       "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n");
    expect_mesh(detail::read_off_mesh(cube),
                test::kCubeVertices, test::kCubeTriangles);
    // A pentagon gives three triangles, all with the polygon's corners, around its first.
    const std::string pyramid = dir.write("pyramid.off",
                                          "OFF\n6 6 10\n0 0 0\n2 0 0\n3 2 0\n1 3 0\n-1 2 0\n1.5 1.25 4\n"
                                          "5 4 3 2 1 0\n3 0 1 5\n3 1 2 5\n3 2 3 5\n3 3 4 5\n3 4 0 5\n");
    expect_mesh(detail::read_off_mesh(pyramid),
                {{0, 0, 0}, {2, 0, 0}, {3, 2, 0}, {1, 3, 0}, {-1, 2, 0}, {1.5, 1.25, 4}},
                test::kPyramidTriangles);
}

TEST(OffReader, KeywordVariantsReadOnlyThePosition) {
    const TempDir dir;
    struct Case {
        const char* name;
        std::string text;
    };
    const std::vector<Case> cases{
        {"counts on the keyword line", "OFF 4 4 6\n" + kTetVertexLines + kTetFaceLines},
        {"no edge count", "OFF\n4 4\n" + kTetVertexLines + kTetFaceLines},
        {"colours (COFF)", "COFF\n4 4 6\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n"
                           "0 0 1 0.5 0.5 0.5 1\n" + kTetFaceLines},
        {"normals (NOFF)", "NOFF\n4 4 0\n0 0 0 -1 -1 -1\n1 0 0 1 0 0\n0 1 0 0 1 0\n0 0 1 0 0 1\n" + kTetFaceLines},
        {"texture, colour, normal (STCNOFF)",
         "STCNOFF\n4 4 0\n0 0 0 0 0 1 0 0 1 0 0 1\n1 0 0 1 0 0 1 0 1 0 0 1\n"
         "0 1 0 0 1 0 0 1 1 0 0 1\n0 0 1 1 1 0 1 1 0 0 1 1\n" + kTetFaceLines},
        {"homogeneous (4OFF)", "4OFF\n4 4 6\n0 0 0 2\n2 0 0 2\n0 0.5 0 0.5\n0 0 -3 -3\n" + kTetFaceLines},
        {"dimension on its own line (nOFF)", "nOFF\n3\n4 4 6\n" + kTetVertexLines + kTetFaceLines},
        {"dimension and counts on the keyword line (nOFF)", "nOFF 3 4 4 6\n" + kTetVertexLines + kTetFaceLines},
        {"comments, blank lines, face colours",
         "# made by hand\n\nOFF # the keyword\n\n4 4 6 # counts\n# the vertices\n0 0 0 # v0\n1 0 0\n\n0 1 0\n"
         "0 0 1\n3 0 2 1 255 0 0\n3 0 1 3 0.5 0.5 0.5 1\n3 0 3 2 7\n3 1 2 3\n\n# the end\n\n"},
        {"windows line ends", "OFF\r\n4 4 6\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n0 0 1 # last\r\n"
                              "3 0 2 1\r\n3 0 1 3\r\n3 0 3 2\r\n3 1 2 3\r\n\r\n"},
    };
    int k = 0;
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string p = dir.write("case" + std::to_string(k++) + ".off", c.text);
        expect_mesh(detail::read_off_mesh(p), kTetVertices, kTetTriangles);
    }
    // No faces at all is read (as no triangles), and fractional, signed, exponent values.
    const std::string p = dir.write("values.off", "OFF\n2 0 0\n-1.5e2 +0.25 3E-3\n.5 -0 1e+1\n");
    expect_mesh(detail::read_off_mesh(p), {{-150, 0.25, 0.003}, {0.5, 0, 10}}, {});
}

TEST(OffReader, BadFacesNameTheFileAndTheLine) {
    const TempDir dir;
    const std::string head = "OFF\n4 4 6\n" + kTetVertexLines;  // faces from line 7
    expect_error(dir.write("range.off", head + "3 0 2 1\n3 0 1 4\n3 0 3 2\n3 1 2 3\n"), "line 8: ",
                 "the face uses vertex 4 but there are 4 vertices");
    expect_error(dir.write("negative.off", head + "3 0 -1 2\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"), "line 7: ",
                 "the face uses vertex -1");
    expect_error(dir.write("two.off", head + "3 0 2 1\n3 0 1 3\n2 0 3\n3 1 2 3\n"), "line 9: ",
                 "a face needs at least 3 corners, this one has 2");
    expect_error(dir.write("zero.off", head + "0\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"), "line 7: ",
                 "a face needs at least 3 corners, this one has 0");
    expect_error(dir.write("short.off", head + "3 0 2 1\n3 0 1 3\n3 0 3 2\n4 1 2 3\n"), "line 10: ",
                 "the face declares 4 corners but lists 3");
    expect_error(dir.write("word.off", head + "3 0 x 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"), "line 7: ",
                 "'x' is not a vertex index");
    expect_error(dir.write("fraction.off", head + "3 0 2 1.5\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"), "line 7: ",
                 "'1.5' is not a vertex index");
    expect_error(dir.write("count.off", head + "3 0 2 1\n-3 0 1 3\n3 0 3 2\n3 1 2 3\n"), "line 8: ",
                 "'-3' is not a corner count");
}

TEST(OffReader, BadVerticesNameTheFileAndTheLine) {
    const TempDir dir;
    for (const char* word : {"nan", "inf", "-inf", "1e400", "0x10", "1,5"}) {
        SCOPED_TRACE(word);
        const std::string p =
            dir.write("value.off", "OFF\n4 4 6\n0 0 0\n1 0 " + std::string(word) + "\n0 1 0\n0 0 1\n" + kTetFaceLines);
        expect_error(p, "line 4: ", "'" + std::string(word) + "' is not a finite number");
    }
    expect_error(dir.write("xy.off", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1\n0 0 1\n" + kTetFaceLines), "line 5: ",
                 "vertex 2 needs x, y and z");
    expect_error(dir.write("w0.off", "4OFF\n4 4 6\n0 0 0 1\n1 0 0 0\n0 1 0 1\n0 0 1 1\n" + kTetFaceLines), "line 4: ",
                 "vertex 1 has w = 0");
}

TEST(OffReader, AHomogeneousVertexThatOverflowsIsAnError) {
    const TempDir dir;
    const std::string p = dir.write("overflow.off", "4OFF\n3 1 0\n1 0 0 1\n1e308 0 0 1e-308\n0 1 0 1\n3 0 1 2\n");
    expect_error(p, "line 4: ", "vertex 1");
}

TEST(OffReader, CountsMustMatchTheFile) {
    const TempDir dir;
    // Too few vertices or faces: the file ends early.
    expect_error(dir.write("few_vertices.off", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n"), "",
                 "the file ends after 3 of its 4 vertices");
    expect_error(dir.write("few_faces.off", "OFF\n4 4 6\n" + kTetVertexLines + "3 0 2 1\n3 0 1 3\n3 0 3 2\n"), "",
                 "the file ends after 3 of its 4 faces");
    // Anything but blank lines and comments after the faces: a face count too small.
    expect_error(dir.write("more_faces.off", "OFF\n4 3 6\n" + kTetVertexLines + kTetFaceLines), "line 10: ",
                 "data after the 3 faces the header declares");
    expect_error(dir.write("garbage.off", "OFF\n4 4 6\n" + kTetVertexLines + kTetFaceLines + "\n# note\nend\n"),
                 "line 13: ", "data after the 4 faces");
    // Counts the file cannot hold are refused before anything is read.
    expect_error(dir.write("huge.off", "OFF\n1000000 1 0\n0 0 0\n"), "",
                 "the header declares 1000000 vertices and 1 faces, more than its");
    expect_error(dir.write("missing.off", "OFF\n4\n"), "", "the vertex and face counts are missing");
    expect_error(dir.write("word.off", "OFF\nfour 4 6\n"), "line 2: ", "'four' is not a vertex or face count");
    expect_error(dir.write("negative.off", "OFF\n4 -1 6\n"), "line 2: ", "'-1' is not a vertex or face count");
    expect_error(dir.write("four.off", "OFF\n4 4 6 8\n" + kTetVertexLines + kTetFaceLines), "line 2: ",
                 "expected 'VERTICES FACES EDGES'");
}

TEST(OffReader, OtherFilesAreRefusedByName) {
    const TempDir dir;
    expect_error(dir.write("ply.off", "ply\nformat ascii 1.0\n"), "", "not an OFF file (it should start with OFF, not 'ply')");
    expect_error(dir.write("xoff.off", "XOFF\n4 4 6\n"), "", "not an OFF file");
    expect_error(dir.write("offx.off", "OFFX\n4 4 6\n"), "", "not an OFF file");
    expect_error(dir.write("binary.off", "OFF BINARY\n"), "", "binary OFF is not read");
    // A file's bytes are quoted escaped: the message is printable ASCII (and valid UTF-8).
    expect_error(dir.write("bytes.off", std::string("\x1b[2J\xff\x01 4 6\n")), "",
                 "not an OFF file (it should start with OFF, not '\\x1b[2J\\xff\\x01')");
    expect_error(dir.write("empty.off", ""), "", "the file is empty");
    expect_error(dir.write("comments.off", "# nothing\n\n   \n"), "", "the file is empty");
    expect_error(dir.write("dim4.off", "nOFF\n4\n4 4 6\n"), "line 2: ", "only 3-dimensional nOFF files are read");
    expect_error((dir.path / "absent.off").string(), "", "cannot open");
}

}  // namespace
}  // namespace uos
