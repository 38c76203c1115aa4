// detail::read_ply_body and detail::read_ply_values (native/src/io/ply_values.cpp): the values of
// hand-built PLY bodies, ascii and binary of either byte order, per element and column: every
// scalar type at its limits, list properties, properties and elements not asked for skipped;
// and the refusals (a truncated body, data after it, non-finite values, a float property
// beyond a float, ascii lines with too few or too many values, ...) as an Error naming the file
// and the line (ascii) or the element.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "io/ply_header.h"
#include "io/ply_values.h"
#include "test_errors.h"
#include "io/ply_test_values.h"
#include "test_files.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using detail::PlyColumns;
using detail::PlyElementValues;
using detail::PlyHeader;
using detail::read_ply_body;
using detail::read_ply_header;
using detail::read_ply_values;
using test::error_of;
using test::put;

using test::TempDir;  // a fresh folder per test

const char* const kFormats[] = {"ascii", "binary_little_endian", "binary_big_endian"};

const auto value = test::ply_value;

/// The end of an element: a line end in ascii, nothing in binary.
void end_element(std::string& out, const std::string& format) {
    if (format == "ascii") out += "\n";
}

/// The body of @p path as read_ply_body reads it, with the header read from the file.
std::vector<PlyElementValues> body_of(const std::string& path, const std::vector<PlyColumns>& wanted) {
    return read_ply_body(path, read_ply_header(path), wanted);
}

/// The message read_ply_body(@p path, its header, @p wanted) throws.
std::string body_error(const std::string& path, const std::vector<PlyColumns>& wanted) {
    const PlyHeader h = read_ply_header(path);
    return error_of([&] { read_ply_body(path, h, wanted); });
}

PlyColumns scalars(std::vector<std::string> names, std::string list = "") {
    PlyColumns c;
    c.scalars = std::move(names);
    c.list = std::move(list);
    return c;
}

TEST(PlyValues, EveryScalarTypeAtItsLimitsInEveryFormat) {
    const TempDir dir;
    const std::vector<std::string> canonical{"char", "uchar", "short", "ushort", "int", "uint", "float", "double"};
    const std::vector<std::string> sized{"int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
    const double fmax = double(std::numeric_limits<float>::max());
    // Two elements: each type's least and greatest values (or other exact ones for floats).
    const std::vector<std::vector<double>> rows{
        {-128, 0, -32768, 0, -2147483648.0, 0, double(0.1f), 0.1},
        {127, 255, 32767, 65535, 2147483647.0, 4294967295.0, -fmax, -1e300}};
    int file = 0;
    for (const char* format : kFormats)
        for (const auto* names : {&canonical, &sized}) {
            SCOPED_TRACE(std::string(format) + ", " + (*names)[0]);
            std::string text = std::string("ply\nformat ") + format + " 1.0\nelement sample 2\n";
            for (std::size_t k = 0; k < names->size(); ++k) {
                text += "property " + (*names)[k] + " p" + std::to_string(k) + "\n";
                if (k == 3) text += "property double skipped\n";  // one not asked for among them
            }
            text += "end_header\n";
            for (const auto& row : rows) {
                for (std::size_t k = 0; k < row.size(); ++k) {
                    value(text, (*names)[k], row[k], format);
                    if (k == 3) value(text, "double", 99.5, format);
                }
                end_element(text, format);
            }
            const std::string path = dir.write("types" + std::to_string(file++) + ".ply", text);
            // Asked for in reverse order: the columns come back in the order asked.
            std::vector<std::string> asked;
            for (std::size_t k = names->size(); k-- > 0;) asked.push_back("p" + std::to_string(k));
            const auto out = body_of(path, {scalars(asked)});
            ASSERT_EQ(out.size(), 1u);
            ASSERT_EQ(out[0].scalars.size(), asked.size());
            EXPECT_TRUE(out[0].list_start.empty());
            EXPECT_TRUE(out[0].list_items.empty());
            for (std::size_t k = 0; k < asked.size(); ++k) {
                const std::size_t column = asked.size() - 1 - k;
                EXPECT_EQ(out[0].scalars[k], (std::vector<double>{rows[0][column], rows[1][column]}))
                    << (*names)[column];
            }
        }
}

TEST(PlyValues, BothByteOrdersAreReallyRead) {
    // The same value in the two binary orders reads alike, and the bytes differ.
    const TempDir dir;
    std::string le = "ply\nformat binary_little_endian 1.0\nelement v 1\nproperty int a\nproperty ushort b\nend_header\n";
    std::string be = "ply\nformat binary_big_endian 1.0\nelement v 1\nproperty int a\nproperty ushort b\nend_header\n";
    put<std::int32_t>(le, 0x01020304, false);
    put<std::uint16_t>(le, 0x0506, false);
    put<std::int32_t>(be, 0x01020304, true);
    put<std::uint16_t>(be, 0x0506, true);
    EXPECT_EQ(le.substr(le.size() - 6), std::string("\x04\x03\x02\x01\x06\x05", 6));
    EXPECT_EQ(be.substr(be.size() - 6), std::string("\x01\x02\x03\x04\x05\x06", 6));
    for (const std::string& text : {le, be}) {
        const auto out = body_of(dir.write("order.ply", text), {scalars({"a", "b"})});
        ASSERT_EQ(out[0].scalars.size(), 2u);
        EXPECT_EQ(out[0].scalars[0], std::vector<double>{double(0x01020304)});
        EXPECT_EQ(out[0].scalars[1], std::vector<double>{double(0x0506)});
    }
}

/// A file of five elements: material (a scalar and a list), vertex (five scalars), face (a
/// scalar and two lists), edge (two scalars) and "nothing" (no properties, five of them).
std::string mixed_file(const std::string& format) {
    std::string t = "ply\nformat " + format +
                    " 1.0\ncomment mixed\nelement material 2\nproperty uchar red\nproperty list ushort float weights\n"
                    "element vertex 3\nproperty double nx\nproperty float x\nproperty float y\nproperty float z\n"
                    "property uchar alpha\nelement face 2\nproperty int flags\nproperty list uchar int vertex_indices\n"
                    "property list uint8 float32 texcoord\nelement edge 1\nproperty int a\nproperty int b\n"
                    "element nothing 5\nend_header\n";
    const auto list = [&](const std::string& count, const std::string& item, const std::vector<double>& v) {
        value(t, count, double(v.size()), format);
        for (double x : v) value(t, item, x, format);
    };
    value(t, "uchar", 7, format);
    list("ushort", "float", {0.5, 0.25});
    end_element(t, format);
    value(t, "uchar", 8, format);
    list("ushort", "float", {});
    end_element(t, format);
    const double xyz[3][3] = {{1, 2, 3}, {-1.5, 0, 4}, {0.25, 8, -2}};
    for (int i = 0; i < 3; ++i) {
        value(t, "double", 0.125 * i, format);
        for (double c : xyz[i]) value(t, "float", c, format);
        value(t, "uchar", 250 + i, format);
        end_element(t, format);
    }
    value(t, "int", -9, format);
    list("uchar", "int", {0, 1, 2});
    list("uchar", "float", {0.5, 1.5});
    end_element(t, format);
    value(t, "int", 3, format);
    list("uchar", "int", {2, 1, 0, 1});
    list("uchar", "float", {});
    end_element(t, format);
    value(t, "int", 0, format);
    value(t, "int", 1, format);
    end_element(t, format);
    return t;
}

TEST(PlyValues, ListsOtherPropertiesAndElementsSkipped) {
    const TempDir dir;
    for (const char* format : kFormats) {
        SCOPED_TRACE(format);
        const std::string path = dir.write(std::string("mixed_") + format + ".ply", mixed_file(format));
        // Nothing of material, two vertex columns, face flags and indices; edge and nothing not
        // in the request at all.
        const auto out = body_of(path, {PlyColumns(), scalars({"z", "x"}), scalars({"flags"}, "vertex_indices")});
        ASSERT_EQ(out.size(), 5u);
        EXPECT_TRUE(out[0].scalars.empty());
        EXPECT_TRUE(out[0].list_start.empty());
        EXPECT_TRUE(out[0].list_items.empty());
        ASSERT_EQ(out[1].scalars.size(), 2u);
        EXPECT_EQ(out[1].scalars[0], (std::vector<double>{3, 4, -2}));
        EXPECT_EQ(out[1].scalars[1], (std::vector<double>{1, -1.5, 0.25}));
        EXPECT_TRUE(out[1].list_start.empty());
        ASSERT_EQ(out[2].scalars.size(), 1u);
        EXPECT_EQ(out[2].scalars[0], (std::vector<double>{-9, 3}));
        EXPECT_EQ(out[2].list_start, (std::vector<std::uint64_t>{0, 3, 7}));
        EXPECT_EQ(out[2].list_items, (std::vector<double>{0, 1, 2, 2, 1, 0, 1}));
        for (std::size_t e : {3u, 4u}) {
            EXPECT_TRUE(out[e].scalars.empty());
            EXPECT_TRUE(out[e].list_start.empty());
            EXPECT_TRUE(out[e].list_items.empty());
        }
        // The other lists (one empty at the end), and every element asked for.
        const auto other = body_of(path, {scalars({"red"}, "weights"), scalars({"alpha", "nx", "y"}),
                                          scalars({}, "texcoord"), scalars({"b", "a"}), PlyColumns()});
        ASSERT_EQ(other.size(), 5u);
        EXPECT_EQ(other[0].scalars, (std::vector<std::vector<double>>{{7, 8}}));
        EXPECT_EQ(other[0].list_start, (std::vector<std::uint64_t>{0, 2, 2}));
        EXPECT_EQ(other[0].list_items, (std::vector<double>{0.5, 0.25}));
        EXPECT_EQ(other[1].scalars, (std::vector<std::vector<double>>{{250, 251, 252}, {0, 0.125, 0.25}, {2, 0, 8}}));
        EXPECT_TRUE(other[2].scalars.empty());
        EXPECT_EQ(other[2].list_start, (std::vector<std::uint64_t>{0, 2, 2}));
        EXPECT_EQ(other[2].list_items, (std::vector<double>{0.5, 1.5}));
        EXPECT_EQ(other[3].scalars, (std::vector<std::vector<double>>{{1}, {0}}));
        // read_ply_values: the scalars of one element, in the order asked.
        const PlyHeader h = read_ply_header(path);
        const auto v = read_ply_values(path, h, h.elements[1], {"y", "alpha"});
        EXPECT_EQ(v, (std::vector<std::vector<double>>{{2, 0, 8}, {250, 251, 252}}));
        const auto f = read_ply_values(path, h, h.elements[2], {"flags"});
        EXPECT_EQ(f, (std::vector<std::vector<double>>{{-9, 3}}));
        EXPECT_TRUE(read_ply_values(path, h, h.elements[3], {}).empty());
    }
}

TEST(PlyValues, AsciiBodiesTakeBlankLinesCrLfAndSpaces) {
    const TempDir dir;
    const std::string header =
        "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty float x\r\nproperty double y\r\nend_header\r\n";
    const auto out = body_of(dir.write("crlf.ply", header + "\r\n  0.1\t 0.1  \r\n\r\n   \r\n-2.5e-3 +7\r\n\r\n"),
                             {scalars({"x", "y"})});
    // A float property holds a float: 0.1 is read as the float nearest it, a double as written.
    EXPECT_EQ(out[0].scalars, (std::vector<std::vector<double>>{{double(0.1f), double(-2.5e-3f)}, {0.1, 7}}));
}

TEST(PlyValues, AsciiFloatBeyondAFloatIsRefused) {
    const TempDir dir;
    const std::string header =
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty double y\nend_header\n";
    // Beyond a float: no float holds it (3.5e38 > FLT_MAX, and it does not round down to it).
    for (const char* big : {"1e39", "3.5e38", "-1e300"}) {
        const std::string path = dir.write("big.ply", header + "1 1\n" + big + " 1\n");
        EXPECT_EQ(body_error(path, {scalars({"x", "y"})}), path + ": vertex 1 has a NaN or infinite 'x'") << big;
    }
    // A double property holds it; the greatest float is a float.
    const std::string path = dir.write("double.ply", header + "3.4028234663852886e38 1e39\n-1 -1e300\n");
    const auto out = body_of(path, {scalars({"x", "y"})});
    EXPECT_EQ(out[0].scalars,
              (std::vector<std::vector<double>>{{double(std::numeric_limits<float>::max()), -1}, {1e39, -1e300}}));
}

TEST(PlyValues, AsciiIntegersMustBeWholeAndInRange) {
    const TempDir dir;
    const std::string header = "ply\nformat ascii 1.0\nelement vertex 1\nproperty uchar a\nproperty short b\n"
                               "property uint c\nproperty list uchar int d\nend_header\n";
    // At the limits of each type: read.
    const std::string fine = dir.write("fine.ply", header + "255 -32768 4294967295 2 -2147483648 2147483647\n");
    const auto out = body_of(fine, {scalars({"a", "b", "c"}, "d")});
    EXPECT_EQ(out[0].scalars, (std::vector<std::vector<double>>{{255}, {-32768}, {4294967295.0}}));
    EXPECT_EQ(out[0].list_items, (std::vector<double>{-2147483648.0, 2147483647.0}));
    // A fraction or a value beyond the type, in a property read: refused, naming the line,
    // the value, the type and the property.
    const struct {
        const char* line;
        const char* what;
    } bad[] = {
        {"1.5 0 0 0", "'1.5' is not a whole number that the uchar property 'a' can hold"},
        {"256 0 0 0", "'256' is not a whole number that the uchar property 'a' can hold"},
        {"-1 0 0 0", "'-1' is not a whole number that the uchar property 'a' can hold"},
        {"0 32768 0 0", "'32768' is not a whole number that the short property 'b' can hold"},
        {"0 0 4294967296 0", "'4294967296' is not a whole number that the uint property 'c' can hold"},
        {"0 0 0 1 0.25", "'0.25' is not a whole number that the int property 'd' can hold"},
        {"0 0 0 1 2147483648", "'2147483648' is not a whole number that the int property 'd' can hold"},
    };
    int k = 0;
    for (const auto& b : bad) {
        const std::string path = dir.write("bad" + std::to_string(k++) + ".ply", header + b.line + "\n");
        EXPECT_EQ(body_error(path, {scalars({"a", "b", "c"}, "d")}), path + ": line 9: " + b.what) << b.line;
    }
    // A property not read is not checked (only what the reader uses must be right).
    const std::string unread = dir.write("unread.ply", header + "1.5 0.5 0 0\n");
    EXPECT_EQ(body_of(unread, {scalars({"c"})})[0].scalars, (std::vector<std::vector<double>>{{0}}));
}

TEST(PlyValues, NonFiniteValuesAreRefused) {
    const TempDir dir;
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    for (const char* format : {"binary_little_endian", "binary_big_endian"}) {
        SCOPED_TRACE(format);
        const std::string header = std::string("ply\nformat ") + format +
                                   " 1.0\nelement vertex 3\nproperty float x\nproperty double y\nend_header\n";
        struct Case {
            int element;
            bool y;
            double v;
        };
        for (const Case c : {Case{1, true, nan}, Case{0, false, inf}, Case{2, false, -inf}, Case{2, true, nan},
                             Case{1, false, nan}}) {
            std::string t = header;
            for (int i = 0; i < 3; ++i) {
                value(t, "float", i == c.element && !c.y ? c.v : 1.0, format);
                value(t, "double", i == c.element && c.y ? c.v : 2.0, format);
            }
            const std::string path = dir.write("nonfinite.ply", t);
            EXPECT_EQ(body_error(path, {scalars({"x", "y"})}),
                      path + ": vertex " + std::to_string(c.element) + " has a NaN or infinite '" + (c.y ? "y" : "x") +
                          "'");
        }
    }
    // Ascii: a word that is not a finite number, with its line (the header is lines 1-5).
    const std::string header = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n";
    for (const char* word : {"nan", "NaN", "inf", "-inf", "infinity", "1e309", "0x10", "abc", "1,5", "#", "1..2"}) {
        const std::string path = dir.write("word.ply", header + "1\n" + word + "\n");
        EXPECT_EQ(body_error(path, {scalars({"x"})}), path + ": line 7: '" + word + "' is not a finite number");
    }
}

// Ascii, one element a line: the header is lines 1-8, the vertices from line 9.
const std::string kAsciiHeader =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nelement face 1\n"
    "property list uchar int vertex_indices\nend_header\n";

TEST(PlyValues, AsciiLinesWithTooFewOrTooManyValuesNameTheLine) {
    const TempDir dir;
    const std::vector<PlyColumns> wanted{scalars({"x", "y"}), scalars({}, "vertex_indices")};
    const auto expect = [&](const std::string& body, const std::string& what) {
        const std::string path = dir.write("lines.ply", kAsciiHeader + body);
        EXPECT_EQ(body_error(path, wanted), path + ": " + what) << body;
    };
    // The good file first (a blank line between elements is skipped).
    const std::string good = dir.write("good.ply", kAsciiHeader + "1 2\n\n3 4\n3 0 1 1\n");
    const auto out = body_of(good, wanted);
    EXPECT_EQ(out[0].scalars, (std::vector<std::vector<double>>{{1, 3}, {2, 4}}));
    EXPECT_EQ(out[1].list_start, (std::vector<std::uint64_t>{0, 3}));
    EXPECT_EQ(out[1].list_items, (std::vector<double>{0, 1, 1}));

    expect("1 2\n3\n3 0 1 1\n", "line 10: too few values for a vertex element");
    expect("1 2\n\n\n3\n3 0 1 1\n", "line 12: too few values for a vertex element");  // blank lines are counted
    expect("1 2\n3 4 5\n3 0 1 1\n", "line 10: more values than the 2 properties of a vertex element (one element per line)");
    expect("1 2 3 4\n3 0 1 1\n", "line 9: more values than the 2 properties of a vertex element (one element per line)");
    expect("1 2\n3 4\n3 0 1\n", "line 11: too few values for a face element");
    expect("1 2\n3 4\n2 0 1 1\n", "line 11: more values than the 1 properties of a face element (one element per line)");
    for (const char* count : {"1.5", "-1", "99"})
        expect(std::string("1 2\n3 4\n") + count + " 0 1 1\n",
               "line 11: a list count must be a whole number no larger than the line");
    expect("1 2\n\n3 x\n3 0 1 1\n", "line 11: 'x' is not a finite number");
    expect("1 2\n3 4\n3 0 1 1\n\n7\n",
           "line 13: data after the elements the header declares (is a count in the header too small?)");
    expect("1 2\n3 4\n3 0 1 1\n3 0 1 1\n",
           "line 12: data after the elements the header declares (is a count in the header too small?)");
    // Ends early (with bytes enough for the declared counts, so that the line reader finds it).
    expect("1.00000 2.00000\n3.00000 4.00000\n", "the PLY data ends before the 1 face elements the header declares");
    expect("1.00000 2.00000\n\n\n\n", "the PLY data ends before the 2 vertex elements the header declares");
    // More elements than the body's bytes could hold: refused before reading.
    expect("1 2\n3 4\n", "the header declares 1 face elements, more than its 8 bytes of data can hold");
    expect("", "the header declares 2 vertex elements, more than its 0 bytes of data can hold");
}

// A valid ascii body whose last value has no line end after it (the size check counted a
// space after every value).
TEST(PlyValues, AsciiLastValueWithoutLineEnd) {
    const TempDir dir;
    const std::string path =
        dir.write("noeol.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n5");
    EXPECT_EQ(body_of(path, {scalars({"x"})})[0].scalars, (std::vector<std::vector<double>>{{5}}));
    const std::string three = dir.write(
        "noeol3.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                      "property float z\nend_header\n0 1 2");
    EXPECT_EQ(body_of(three, {scalars({"x", "y", "z"})})[0].scalars, (std::vector<std::vector<double>>{{0}, {1}, {2}}));
}

TEST(PlyValues, BinaryBodiesThatEndEarlyOrGoOnAreRefused) {
    const TempDir dir;
    for (const char* format : {"binary_little_endian", "binary_big_endian"}) {
        SCOPED_TRACE(format);
        const std::string fmt = format;
        const std::string header = "ply\nformat " + fmt +
                                   " 1.0\nelement vertex 2\nproperty float x\nproperty float y\nelement face 2\n"
                                   "property list char int vertex_indices\nend_header\n";
        const auto body = [&](double second_count) {
            std::string t = header;
            for (double v : {1.0, 2.0, 3.0, 4.0}) value(t, "float", v, fmt);
            value(t, "char", 2, fmt);
            value(t, "int", 0, fmt);
            value(t, "int", 1, fmt);
            value(t, "char", second_count, fmt);
            for (int k = 0; k < int(second_count); ++k) value(t, "int", 5 + k, fmt);
            return t;
        };
        const std::string good = body(1);
        ASSERT_EQ(good.size() - header.size(), 16u + 1 + 8 + 1 + 4);
        for (const bool wanted_list : {true, false}) {
            SCOPED_TRACE(wanted_list ? "list asked for" : "list skipped");
            const std::vector<PlyColumns> wanted{scalars({"y"}), scalars({}, wanted_list ? "vertex_indices" : "")};
            const std::string ok = dir.write("good.ply", good);
            const auto out = body_of(ok, wanted);
            EXPECT_EQ(out[0].scalars, (std::vector<std::vector<double>>{{2, 4}}));
            if (wanted_list) {
                EXPECT_EQ(out[1].list_start, (std::vector<std::uint64_t>{0, 2, 3}));
                EXPECT_EQ(out[1].list_items, (std::vector<double>{0, 1, 5}));
            } else {
                EXPECT_TRUE(out[1].list_start.empty());
            }
            const auto expect = [&](const std::string& bytes, const std::string& what) {
                const std::string path = dir.write("bad.ply", bytes);
                EXPECT_EQ(body_error(path, wanted), path + ": " + what);
            };
            const std::string ends_early = "the PLY data ends before the 2 face elements the header declares";
            expect(good.substr(0, good.size() - 1), ends_early);
            expect(good.substr(0, good.size() - 4), ends_early);
            expect(body(0).substr(0, good.size() - 5), ends_early);  // no second face
            // 15 bytes cannot hold two vertices of 8: refused before reading.
            expect(good.substr(0, header.size() + 15),
                   "the header declares 2 vertex elements, more than its 15 bytes of data can hold");
            expect(good + std::string(8, '\0'),
                   "8 bytes after the elements the header declares (is a count in the header too small?)");
            expect(good + "abc", "3 bytes after the elements the header declares (is a count in the header too small?)");
            expect(body(-2), "a negative list count in face 1");
            expect(body(127).substr(0, good.size() + 8), ends_early);  // a count beyond the bytes left
            expect(body(9).substr(0, good.size() + 8), ends_early);    // items beyond the bytes left
        }
        // Counts the file cannot hold are refused before anything is read.
        std::string many = header;
        many.replace(many.find("vertex 2"), 8, "vertex 1000");
        const std::string path = dir.write("many.ply", many + good.substr(header.size()));
        EXPECT_EQ(body_error(path, {scalars({"x"})}),
                  path + ": the header declares 1000 vertex elements, more than its 30 bytes of data can hold");
        std::string faces = header;
        faces.replace(faces.find("face 2"), 6, "face 18446744073709551615");
        const std::string path2 = dir.write("faces.ply", faces + good.substr(header.size()));
        EXPECT_EQ(body_error(path2, {scalars({"x"})}),
                  path2 + ": the header declares 18446744073709551615 face elements, more than its 30 bytes of data "
                          "can hold");
    }
}

TEST(PlyValues, ElementsWithoutPropertiesTakeNoBytes) {
    const TempDir dir;
    for (const char* format : kFormats) {
        SCOPED_TRACE(format);
        const std::string fmt = format;
        std::string t = "ply\nformat " + fmt +
                        " 1.0\nelement empty 18446744073709551615\nelement vertex 1\nproperty short x\n"
                        "element none 3\nend_header\n";
        value(t, "short", -7, fmt);
        end_element(t, fmt);
        const auto out = body_of(dir.write("empty.ply", t), {PlyColumns(), scalars({"x"})});
        ASSERT_EQ(out.size(), 3u);
        EXPECT_TRUE(out[0].scalars.empty());
        EXPECT_EQ(out[1].scalars, (std::vector<std::vector<double>>{{-7}}));
        EXPECT_TRUE(out[2].scalars.empty());
    }
}

TEST(PlyValues, RequestsMustMatchTheHeader) {
    const TempDir dir;
    const std::string path = dir.write("tet.ply", kAsciiHeader + "1 2\n3 4\n3 0 1 1\n");
    EXPECT_EQ(body_error(path, {scalars({"x", "w"})}), path + ": the PLY vertex elements have no 'w' property");
    EXPECT_EQ(body_error(path, {PlyColumns(), scalars({}, "vertex_index")}),
              path + ": the PLY face elements have no 'vertex_index' property");
    EXPECT_EQ(body_error(path, {PlyColumns(), scalars({"vertex_indices"})}),
              path + ": the PLY property 'vertex_indices' is a list, not a number");
    EXPECT_EQ(body_error(path, {scalars({}, "x")}), path + ": the PLY property 'x' is a number, not a list");
    const PlyHeader h = read_ply_header(path);
    EXPECT_EQ(error_of([&] { read_ply_values(path, h, h.elements[1], {"flags"}); }),
              path + ": the PLY face elements have no 'flags' property");
    EXPECT_EQ(read_ply_values(path, h, h.elements[0], {"y", "x"}), (std::vector<std::vector<double>>{{2, 4}, {1, 3}}));
    // A name asked for twice is refused (one slot per property: its first vector stayed empty).
    EXPECT_EQ(body_error(path, {scalars({"y", "x", "y"})}), path + ": the PLY property 'y' is asked for twice");
}

}  // namespace
}  // namespace uos
