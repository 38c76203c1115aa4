// detail::read_ply_header (native/src/io/ply_header.cpp): the format, the elements with their
// counts, the scalar and list properties (every type name, canonicalised), the comments and
// the byte offset where the body starts, of hand-written PLY headers; detail::ply_type_size for
// every type; and every refusal, as an Error naming the file (and the header line).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "io/ply_header.h"
#include "test_errors.h"
#include "test_files.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using detail::ply_type_size;
using detail::PlyHeader;
using detail::read_ply_header;
using test::error_of;

using test::TempDir;  // a fresh folder per test

/// The message read_ply_header(@p path) throws.
std::string header_error(const std::string& path) {
    return error_of([&] { read_ply_header(path); });
}

/// read_ply_header refuses @p header (written as @p name) with exactly "PATH: line LINE of the
/// PLY header: " followed by @p what.
void expect_line_error(const TempDir& dir, const std::string& name, const std::string& header, int line,
                       const std::string& what) {
    const std::string path = dir.write(name, header);
    EXPECT_EQ(header_error(path), path + ": line " + std::to_string(line) + " of the PLY header: " + what) << header;
}

TEST(PlyHeader, ReadsFormatElementsPropertiesCommentsAndBodyOffset) {
    const TempDir dir;
    int k = 0;
    for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
        SCOPED_TRACE(format);
        const std::string header = std::string("ply\nformat ") + format +
                                   " 1.0\ncomment made by hand\nobj_info not a comment\n"
                                   "element vertex 3\nproperty float x\nproperty float y\nproperty double z\n"
                                   "comment between properties\n"
                                   "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\n"
                                   "element edge 0\nend_header\n";
        const std::string body = "any bytes at all \x01\x02\n";
        const std::string path = dir.write("h" + std::to_string(k++) + ".ply", header + body);
        const PlyHeader h = read_ply_header(path);
        EXPECT_EQ(h.format, format);
        EXPECT_EQ(h.body_offset, header.size());
        EXPECT_EQ(h.comments, (std::vector<std::string>{"made by hand", "between properties"}));
        ASSERT_EQ(h.elements.size(), 3u);
        EXPECT_EQ(h.elements[0].name, "vertex");
        EXPECT_EQ(h.elements[0].count, 3u);
        ASSERT_EQ(h.elements[0].properties.size(), 3u);
        EXPECT_EQ(h.elements[0].properties[0].name, "x");
        EXPECT_EQ(h.elements[0].properties[0].type, "float");
        EXPECT_EQ(h.elements[0].properties[1].name, "y");
        EXPECT_EQ(h.elements[0].properties[2].name, "z");
        EXPECT_EQ(h.elements[0].properties[2].type, "double");
        EXPECT_TRUE(h.elements[0].properties[0].count_type.empty());
        EXPECT_TRUE(h.elements[0].properties[0].item_type.empty());
        EXPECT_EQ(h.elements[1].name, "face");
        EXPECT_EQ(h.elements[1].count, 2u);
        ASSERT_EQ(h.elements[1].properties.size(), 2u);
        EXPECT_EQ(h.elements[1].properties[0].type, "list");
        EXPECT_EQ(h.elements[1].properties[0].name, "vertex_indices");
        EXPECT_EQ(h.elements[1].properties[0].count_type, "uchar");
        EXPECT_EQ(h.elements[1].properties[0].item_type, "int");
        EXPECT_EQ(h.elements[1].properties[1].type, "uchar");
        EXPECT_EQ(h.elements[1].properties[1].name, "flags");
        EXPECT_EQ(h.elements[2].name, "edge");
        EXPECT_EQ(h.elements[2].count, 0u);
        EXPECT_TRUE(h.elements[2].properties.empty());
        // The look-ups.
        ASSERT_NE(h.vertices(), nullptr);
        EXPECT_EQ(h.vertices(), &h.elements[0]);
        EXPECT_EQ(h.element("faces", "face"), &h.elements[1]);
        EXPECT_EQ(h.element("vertices", "points"), nullptr);
        EXPECT_EQ(h.elements[0].property("y"), &h.elements[0].properties[1]);
        EXPECT_EQ(h.elements[0].property("w"), nullptr);
        EXPECT_EQ(h.elements[1].property("vertex_indices"), &h.elements[1].properties[0]);
    }
}

TEST(PlyHeader, VerticesElementIsFoundUnderEitherName) {
    const TempDir dir;
    const PlyHeader h = read_ply_header(
        dir.write("v.ply", "ply\nformat ascii 1.0\nelement face 0\nelement vertices 1\nproperty float x\nend_header\n"));
    ASSERT_NE(h.vertices(), nullptr);
    EXPECT_EQ(h.vertices()->name, "vertices");
    EXPECT_EQ(h.vertices()->count, 1u);
}

TEST(PlyHeader, EveryTypeNameIsAcceptedAndCanonicalised) {
    const TempDir dir;
    const std::vector<std::pair<std::string, std::string>> names{
        {"char", "char"},     {"uchar", "uchar"},   {"short", "short"},   {"ushort", "ushort"},
        {"int", "int"},       {"uint", "uint"},     {"float", "float"},   {"double", "double"},
        {"int8", "char"},     {"uint8", "uchar"},   {"int16", "short"},   {"uint16", "ushort"},
        {"int32", "int"},     {"uint32", "uint"},   {"float32", "float"}, {"float64", "double"}};
    std::string header = "ply\nformat binary_little_endian 1.0\nelement scalars 1\n";
    for (std::size_t k = 0; k < names.size(); ++k)
        header += "property " + names[k].first + " s" + std::to_string(k) + "\n";
    // Lists: every integer type counts, every type is an item.
    header += "element lists 1\n";
    std::vector<std::pair<std::string, std::string>> lists;  // canonical count, item types
    for (const auto& count : names) {
        if (count.second == "float" || count.second == "double") continue;
        for (const auto& item : names) {
            header += "property list " + count.first + " " + item.first + " l" + std::to_string(lists.size()) + "\n";
            lists.emplace_back(count.second, item.second);
        }
    }
    header += "end_header\n";
    const PlyHeader h = read_ply_header(dir.write("types.ply", header));
    ASSERT_EQ(h.elements.size(), 2u);
    ASSERT_EQ(h.elements[0].properties.size(), names.size());
    for (std::size_t k = 0; k < names.size(); ++k) {
        EXPECT_EQ(h.elements[0].properties[k].name, "s" + std::to_string(k));
        EXPECT_EQ(h.elements[0].properties[k].type, names[k].second) << names[k].first;
    }
    ASSERT_EQ(lists.size(), 12u * 16u);
    ASSERT_EQ(h.elements[1].properties.size(), lists.size());
    for (std::size_t k = 0; k < lists.size(); ++k) {
        const auto& p = h.elements[1].properties[k];
        EXPECT_EQ(p.name, "l" + std::to_string(k));
        EXPECT_EQ(p.type, "list");
        EXPECT_EQ(p.count_type, lists[k].first);
        EXPECT_EQ(p.item_type, lists[k].second);
    }
}

TEST(PlyHeader, TypeSizes) {
    EXPECT_EQ(ply_type_size("char"), 1u);
    EXPECT_EQ(ply_type_size("uchar"), 1u);
    EXPECT_EQ(ply_type_size("short"), 2u);
    EXPECT_EQ(ply_type_size("ushort"), 2u);
    EXPECT_EQ(ply_type_size("int"), 4u);
    EXPECT_EQ(ply_type_size("uint"), 4u);
    EXPECT_EQ(ply_type_size("float"), 4u);
    EXPECT_EQ(ply_type_size("double"), 8u);
    // Only canonical names have a size; anything else is 0.
    for (const char* t : {"int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64", "list", "",
                          "long", "int64", "Float", "half"})
        EXPECT_EQ(ply_type_size(t), 0u) << t;
}

TEST(PlyHeader, BodyOffsetCountsCrLfBlankLinesAndEveryByte) {
    const TempDir dir;
    // Windows line ends, blank and space-only lines, spaces around words.
    const std::string header =
        "ply\r\nformat   ascii 1.0\r\n\r\n   \r\ncomment \r\n  element vertex  2  \r\n\tproperty float x\r\n"
        "end_header\r\n";
    const PlyHeader h = read_ply_header(dir.write("crlf.ply", header + "1\r\n2\r\n"));
    EXPECT_EQ(h.format, "ascii");
    EXPECT_EQ(h.body_offset, header.size());
    ASSERT_EQ(h.elements.size(), 1u);
    EXPECT_EQ(h.elements[0].count, 2u);
    ASSERT_EQ(h.elements[0].properties.size(), 1u);
    EXPECT_EQ(h.elements[0].properties[0].name, "x");
    EXPECT_EQ(h.comments, std::vector<std::string>{""});
    // A comment keeps its text after "comment " as written, and "comment" alone is empty.
    const PlyHeader c = read_ply_header(
        dir.write("comments.ply", "ply\ncomment\ncomment  two  spaces \nformat binary_big_endian 1.0\nend_header\n"));
    EXPECT_EQ(c.comments, (std::vector<std::string>{"", " two  spaces "}));
    EXPECT_TRUE(c.elements.empty());
    EXPECT_EQ(c.format, "binary_big_endian");
    // A binary body that looks like header lines is not read as header.
    const std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty uchar x\nend_header\n";
    const PlyHeader b = read_ply_header(dir.write("bin.ply", bin + "\nend_header\nelement face 9\n"));
    EXPECT_EQ(b.body_offset, bin.size());
    EXPECT_EQ(b.elements.size(), 1u);
    // Other keywords (obj_info, unknown ones) are skipped and "end_header" may be followed by words.
    const std::string other = "ply\nformat ascii 1.0\nobj_info a b c\nfoo bar\nelement a 1\nproperty int v\nend_header x\n";
    const PlyHeader o = read_ply_header(dir.write("other.ply", other));
    EXPECT_EQ(o.body_offset, other.size());
    EXPECT_TRUE(o.comments.empty());
    ASSERT_EQ(o.elements.size(), 1u);
    EXPECT_EQ(o.elements[0].properties.size(), 1u);
}

// "end_header" as the file's last line, without a line end: the body starts at the end.
TEST(PlyHeader, EndHeaderAtTheEndOfTheFile) {
    const TempDir dir;
    const std::string text = "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nend_header";
    const PlyHeader h = read_ply_header(dir.write("eof.ply", text));
    EXPECT_EQ(h.body_offset, text.size());
}

TEST(PlyHeader, ElementCountsAreWholeNumbers) {
    const TempDir dir;
    const PlyHeader h = read_ply_header(dir.write(
        "big.ply", "ply\nformat ascii 1.0\nelement a 0\nelement b 007\nelement c 18446744073709551615\nend_header\n"));
    ASSERT_EQ(h.elements.size(), 3u);
    EXPECT_EQ(h.elements[0].count, 0u);
    EXPECT_EQ(h.elements[1].count, 7u);
    EXPECT_EQ(h.elements[2].count, 18446744073709551615ull);
    int k = 0;
    for (const char* count : {"-1", "1.5", "1e3", "+3", "x", "0x10", "3,000"}) {
        const std::string line = std::string("element vertex ") + count;
        expect_line_error(dir, "count" + std::to_string(k++) + ".ply",
                          "ply\nformat ascii 1.0\ncomment c\n" + line + "\nend_header\n", 4,
                          "'" + line + "' is not 'element NAME COUNT'");
    }
    expect_line_error(dir, "nocount.ply", "ply\nformat ascii 1.0\nelement vertex\nend_header\n", 3,
                      "'element vertex' is not 'element NAME COUNT'");
    expect_line_error(dir, "noname.ply", "ply\nformat ascii 1.0\nelement\nend_header\n", 3,
                      "'element' is not 'element NAME COUNT'");
}

TEST(PlyHeader, OnlyVersionOneIsRead) {
    const TempDir dir;
    for (const char* version : {"1.0", "1", "1.00"})
        EXPECT_EQ(read_ply_header(dir.write("v.ply", std::string("ply\nformat ascii ") + version + "\nend_header\n")).format,
                  "ascii")
            << version;
    int k = 0;
    for (const char* version : {"2.0", "0.9", "1.0.1", "x", "nan"})
        expect_line_error(dir, "version" + std::to_string(k++) + ".ply",
                          std::string("ply\nformat binary_little_endian ") + version + "\nend_header\n", 2,
                          std::string("PLY version '") + version + "' is not 1.0, the version this reader knows");
    expect_line_error(dir, "noversion.ply", "ply\nformat ascii\nend_header\n", 2, "unknown format 'format ascii'");
}

TEST(PlyHeader, FilesThatAreNotPlyAreRefused) {
    const TempDir dir;
    int k = 0;
    for (const std::string& text :
         {std::string(), std::string("\n"), std::string("PLY\nformat ascii 1.0\nend_header\n"),
          std::string("ply 1\nformat ascii 1.0\nend_header\n"), std::string("plyx\nformat ascii 1.0\nend_header\n"),
          std::string("format ascii 1.0\nply\nend_header\n"), std::string("solid cube\nfacet normal 0 0 1\n"),
          std::string(100, 'p') + "\n", std::string("ply") + std::string(70, ' ') + "\nformat ascii 1.0\nend_header\n"}) {
        const std::string path = dir.write("not" + std::to_string(k++) + ".ply", text);
        EXPECT_EQ(header_error(path), path + ": not a PLY file") << text.substr(0, 20);
    }
    // "ply" with spaces (within the first line's 64 characters) or "\r\n" is a PLY file.
    EXPECT_EQ(read_ply_header(dir.write("spaces.ply", "  ply  \r\nformat ascii 1.0\nend_header\n")).format, "ascii");
    const std::string missing = dir.file("missing.ply");
    EXPECT_EQ(header_error(missing), missing + ": no such file");
    const std::string folder = dir.path.string();
    EXPECT_EQ(header_error(folder), folder + ": is a folder, not a PLY file");
}

TEST(PlyHeader, HeaderWithoutEndHeaderIsRefused) {
    const TempDir dir;
    const auto no_end = [](const std::string& path) { return path + ": not a PLY file (the header has no end_header line)"; };
    for (const std::string& text :
         {std::string("ply\n"), std::string("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"),
          std::string("ply\nformat ascii 1.0\nend_headers\n1\n"), std::string("ply\nformat ascii 1.0\nEND_HEADER\n")}) {
        const std::string path = dir.write("noend.ply", text);
        EXPECT_EQ(header_error(path), no_end(path)) << text;
    }
    // A line longer than 65536 characters: a binary file, not a header.
    const std::string long_line = dir.write(
        "long.ply", "ply\nformat ascii 1.0\ncomment " + std::string(1 << 16, 'c') + "\nend_header\n");
    EXPECT_EQ(header_error(long_line), no_end(long_line));
    // A comment line of exactly 65536 characters is still a line.
    const std::string just = "ply\nformat ascii 1.0\ncomment " + std::string((1 << 16) - 8, 'c') + "\nend_header\n";
    const PlyHeader h = read_ply_header(dir.write("just.ply", just));
    EXPECT_EQ(h.body_offset, just.size());
    ASSERT_EQ(h.comments.size(), 1u);
    EXPECT_EQ(h.comments[0].size(), std::size_t((1 << 16) - 8));
    // A header of more than 4 MiB of text is refused.
    std::string huge = "ply\nformat ascii 1.0\n";
    const std::string comment = "comment " + std::string(1000, 'c') + "\n";
    while (huge.size() < (std::size_t(1) << 22) + 100000) huge += comment;
    huge += "end_header\n";
    const std::string huge_path = dir.write("huge.ply", huge);
    EXPECT_EQ(header_error(huge_path), no_end(huge_path));
}

TEST(PlyHeader, FormatLinesAreChecked) {
    const TempDir dir;
    expect_line_error(dir, "binary.ply", "ply\nformat binary 1.0\nend_header\n", 2,
                      "unknown format 'format binary 1.0'");
    expect_line_error(dir, "upper.ply", "ply\nformat ASCII 1.0\nend_header\n", 2, "unknown format 'format ASCII 1.0'");
    expect_line_error(dir, "noversion.ply", "ply\nformat ascii\nend_header\n", 2, "unknown format 'format ascii'");
    expect_line_error(dir, "bare.ply", "ply\ncomment first\n\nformat\nend_header\n", 4, "unknown format 'format'");
    const std::string none = dir.write("none.ply", "ply\nelement vertex 0\nend_header\n");
    EXPECT_EQ(header_error(none), none + ": the PLY header has no format line");
}

TEST(PlyHeader, PropertyLinesAreChecked) {
    const TempDir dir;
    // Line numbers count every line, blank ones and comments included.
    expect_line_error(dir, "before.ply", "ply\nformat ascii 1.0\n\ncomment c\nproperty float x\nend_header\n", 5,
                      "a property before any element");
    expect_line_error(dir, "unknown.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty long x\nend_header\n", 4,
                      "unknown property type 'long'");
    expect_line_error(dir, "int64.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty int64 t\n"
                      "end_header\n", 5, "unknown property type 'int64'");
    expect_line_error(dir, "noname.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float\nend_header\n", 4,
                      "'property float' is not 'property TYPE NAME'");
    expect_line_error(dir, "bare.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty\nend_header\n", 4,
                      "'property' is not 'property TYPE NAME'");
    expect_line_error(dir, "listshort.ply",
                      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int\nend_header\n", 4,
                      "'property list uchar int' is not 'property list TYPE TYPE NAME'");
    expect_line_error(dir, "listbare.ply", "ply\nformat ascii 1.0\nelement face 1\nproperty list\nend_header\n", 4,
                      "'property list' is not 'property list TYPE TYPE NAME'");
    int k = 0;
    for (const char* types : {"float int", "double int", "float32 int", "float64 uint", "long int", "uchar long",
                              "list int", "uchar list"}) {
        const std::string line = std::string("property list ") + types + " vertex_indices";
        expect_line_error(dir, "list" + std::to_string(k++) + ".ply",
                          "ply\nformat ascii 1.0\nelement face 1\nproperty int flags\n" + line + "\nend_header\n", 5,
                          "'" + line + "': unknown or non-integer list types");
    }
}

}  // namespace
}  // namespace uos
