// Point-cloud PLY files: range scans with normals, orthographic views or a scanner position.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "uos/core/error.h"
#include "uos/io/point_cloud_io.h"
#include "uos/io/sphere_io.h"

using namespace uos;
namespace fs = std::filesystem;

namespace {

/// A fresh folder per test, removed afterwards.
class PointCloudIo : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               ("uos_point_cloud_io_" + std::to_string(::getpid()) + "_" + info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string file(const std::string& name) const { return (dir_ / name).string(); }
    fs::path dir_;
};

void write_text(const std::string& path, const std::string& text) {
    std::ofstream os(path, std::ios::binary);
    os << text;
}

std::string read_bytes(const std::string& path) {
    std::ifstream is(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>());
}

/// The header of a PLY file (up to and including end_header).
std::string header_of(const std::string& path) {
    const std::string bytes = read_bytes(path);
    const auto end = bytes.find("end_header");
    return end == std::string::npos ? bytes : bytes.substr(0, end + 10);
}

template <class T>
void put(std::string& bytes, T value) {  // little-endian hosts (x86, arm64)
    bytes.append(reinterpret_cast<const char*>(&value), sizeof value);
}

/// Throws uos::Error whose message contains the file's name and every one of @p words.
void expect_error(const std::function<void()>& f, const std::string& path, const std::vector<std::string>& words = {}) {
    try {
        f();
        ADD_FAILURE() << "no uos::Error for " << path;
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(fs::path(path).filename().string()), std::string::npos) << what;
        for (const auto& w : words) EXPECT_NE(what.find(w), std::string::npos) << "'" << w << "' not in: " << what;
    }
}

// Points on a sphere of radius 2 around c, not axis aligned, with irrational coordinates.
std::vector<Vec3> sample_points(std::size_t n) {
    const Vec3 c(0.1, -1.0 / 3.0, std::sqrt(2.0));
    std::vector<Vec3> p;
    for (std::size_t i = 0; i < n; ++i) {
        const double t = 0.7 + 2.1 * double(i) / double(n), f = 2.399963 * double(i);
        p.push_back(c + 2.0 * Vec3(std::sin(t) * std::cos(f), std::sin(t) * std::sin(f), std::cos(t)));
    }
    return p;
}

/// Outward normals only, given three times too long.
RangeScan normals_scan() {
    RangeScan s;
    s.points = sample_points(40);
    const Vec3 c(0.1, -1.0 / 3.0, std::sqrt(2.0));
    for (const Vec3& p : s.points) s.directions.push_back(3.0 * (p - c) / 2.0);
    s.view.assign(s.points.size(), -1);
    return s;
}

/// Three orthographic views used in the order 2, 0, 1 (renumbered on reading) and an
/// unused fourth one.
RangeScan orthographic_scan() {
    RangeScan s;
    s.points = sample_points(45);
    const Vec3 dirs[4] = {Vec3(0, 0, 1), Vec3(1, 1, 0).normalized(), Vec3(-1, 0.2, 0.3).normalized(), Vec3(0, 1, 0)};
    for (const Vec3& d : dirs) {
        ScanView v;
        v.direction = d;
        s.views.push_back(v);
    }
    for (std::size_t i = 0; i < s.points.size(); ++i) {
        const int v = int((i + 2) % 3);
        s.view.push_back(v);
        s.directions.push_back(dirs[v]);
    }
    s.spacing = 0.05;
    return s;
}

/// One scanner at an irrational position.
RangeScan scanner_scan() {
    RangeScan s;
    s.points = sample_points(30);
    ScanView v;
    v.has_position = true;
    v.position = Vec3(std::sqrt(3.0), -4.0 - 1.0 / 7.0, std::acos(-1.0));
    s.views.push_back(v);
    for (const Vec3& p : s.points) {
        s.directions.push_back((v.position - p).normalized());
        s.view.push_back(0);
    }
    s.spacing = 1.0 / 3.0;
    return s;
}

/// Same points (stored as double: exactly), directions within float precision, the same
/// partition into views with the same views, the same spacing.
void expect_same_scan(const RangeScan& a, const RangeScan& b) {
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(b.directions.size(), b.size());
    ASSERT_EQ(b.view.size(), b.size());
    EXPECT_EQ(a.spacing, b.spacing);
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a.points[i], b.points[i]) << "point " << i;
        EXPECT_NEAR((a.directions[i].normalized() - b.directions[i]).norm(), 0.0, 1e-6) << "point " << i;
        EXPECT_NEAR(b.directions[i].norm(), 1.0, 1e-12) << "point " << i;
        EXPECT_EQ(a.view[i] < 0, b.view[i] < 0) << "point " << i;
        for (std::size_t j = 0; j < i; ++j)
            EXPECT_EQ(a.view[i] == a.view[j], b.view[i] == b.view[j]) << "points " << j << ", " << i;
        if (b.view[i] < 0) continue;
        ASSERT_LT(std::size_t(b.view[i]), b.views.size());
        const ScanView& va = a.views[std::size_t(a.view[i])];
        const ScanView& vb = b.views[std::size_t(b.view[i])];
        EXPECT_EQ(va.has_position, vb.has_position);
        if (va.has_position)
            EXPECT_EQ(va.position, vb.position);
        else
            EXPECT_NEAR((va.direction.normalized() - vb.direction).norm(), 0.0, 1e-6);
    }
}

}  // namespace

TEST_F(PointCloudIo, NormalsRoundTripAsciiAndBinary) {
    const RangeScan scan = normals_scan();
    for (const bool ascii : {false, true}) {
        SCOPED_TRACE(ascii ? "ascii" : "binary");
        const std::string path = file(ascii ? "normals_ascii.ply" : "normals.ply");
        write_point_cloud(path, scan, ascii);
        const std::string header = header_of(path);
        EXPECT_NE(header.find(ascii ? "format ascii" : "format binary_little_endian"), std::string::npos) << header;
        EXPECT_NE(header.find("property double x"), std::string::npos) << header;
        EXPECT_NE(header.find("property float nx"), std::string::npos) << header;
        EXPECT_EQ(header.find("view_x"), std::string::npos) << header;
        EXPECT_EQ(header.find("scanner_position"), std::string::npos) << header;
        EXPECT_EQ(header.find("scan_spacing"), std::string::npos) << header;  // spacing unknown
        EXPECT_FALSE(fs::exists(path + ".part"));
        const RangeScan back = read_point_cloud(path);
        EXPECT_TRUE(back.views.empty());
        for (std::int32_t v : back.view) EXPECT_EQ(v, -1);
        expect_same_scan(scan, back);  // the directions come back normalised
        EXPECT_EQ(back.spacing, 0.0);
    }
}

TEST_F(PointCloudIo, OrthographicViewsRoundTripAsciiAndBinary) {
    const RangeScan scan = orthographic_scan();
    for (const bool ascii : {false, true}) {
        SCOPED_TRACE(ascii ? "ascii" : "binary");
        const std::string path = file(ascii ? "views_ascii.ply" : "views.ply");
        write_point_cloud(path, scan, ascii);
        const std::string header = header_of(path);
        EXPECT_NE(header.find("property float view_x"), std::string::npos) << header;
        EXPECT_EQ(header.find("nx"), std::string::npos) << header;
        EXPECT_NE(header.find("comment scan_spacing 0.050000000000000003"), std::string::npos) << header;
        const RangeScan back = read_point_cloud(path);
        ASSERT_EQ(back.views.size(), 3u);  // the unused view is not written
        // Views are numbered in the order of their first point: 2, 0, 1 become 0, 1, 2.
        EXPECT_EQ(back.view[0], 0);
        EXPECT_EQ(back.view[1], 1);
        EXPECT_EQ(back.view[2], 2);
        for (const ScanView& v : back.views) {
            EXPECT_FALSE(v.has_position);
            EXPECT_NEAR(v.direction.norm(), 1.0, 1e-12);
        }
        expect_same_scan(scan, back);
        EXPECT_EQ(back.spacing, 0.05);
    }
}

TEST_F(PointCloudIo, ScannerPositionRoundTripsAsciiAndBinary) {
    const RangeScan scan = scanner_scan();
    for (const bool ascii : {false, true}) {
        SCOPED_TRACE(ascii ? "ascii" : "binary");
        const std::string path = file(ascii ? "scanner_ascii.ply" : "scanner.ply");
        write_point_cloud(path, scan, ascii);
        const std::string header = header_of(path);
        EXPECT_NE(header.find("comment scanner_position 1.7320508075688772 -4.1428571428571432 3.1415926535897931"),
                  std::string::npos)
            << header;
        EXPECT_EQ(header.find("nx"), std::string::npos) << header;
        EXPECT_EQ(header.find("view_x"), std::string::npos) << header;
        const RangeScan back = read_point_cloud(path);
        ASSERT_EQ(back.views.size(), 1u);
        EXPECT_TRUE(back.views[0].has_position);
        EXPECT_EQ(back.views[0].position, scan.views[0].position);  // full double precision
        for (std::int32_t v : back.view) EXPECT_EQ(v, 0);
        for (std::size_t i = 0; i < back.size(); ++i)
            EXPECT_NEAR((back.directions[i] - (back.views[0].position - back.points[i]).normalized()).norm(), 0.0,
                        1e-15);
        expect_same_scan(scan, back);
        EXPECT_EQ(back.spacing, 1.0 / 3.0);
    }
}

TEST_F(PointCloudIo, ReadNormalisesNormalsAndViewDirections) {
    const std::string normals = file("normals.ply");
    write_text(normals,
               "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
               "property float nx\nproperty float ny\nproperty float nz\nend_header\n"
               "0 0 0 0 0 3\n1 2 3 0.5 -0.5 0\n");
    const RangeScan a = read_point_cloud(normals);
    ASSERT_EQ(a.size(), 2u);
    EXPECT_EQ(a.points[1], Vec3(1, 2, 3));
    EXPECT_NEAR((a.directions[0] - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((a.directions[1] - Vec3(1, -1, 0).normalized()).norm(), 0.0, 1e-15);
    EXPECT_EQ(a.view, (std::vector<std::int32_t>{-1, -1}));
    EXPECT_TRUE(a.views.empty());
    EXPECT_EQ(a.spacing, 0.0);

    const std::string views = file("views.ply");
    write_text(views,
               "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\n"
               "property double view_x\nproperty double view_y\nproperty double view_z\nend_header\n"
               "0 0 0 2 0 0\n1 1 1 0 -4 3\n");
    const RangeScan b = read_point_cloud(views);
    ASSERT_EQ(b.views.size(), 2u);
    EXPECT_NEAR((b.directions[0] - Vec3(1, 0, 0)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((b.directions[1] - Vec3(0, -0.8, 0.6)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((b.views[1].direction - Vec3(0, -0.8, 0.6)).norm(), 0.0, 1e-15);

    // Writing normalises too (normals_scan's directions are three units long).
    const std::string written = file("written.ply");
    write_point_cloud(written, normals_scan());
    for (const Vec3& d : read_point_cloud(written).directions) EXPECT_NEAR(d.norm(), 1.0, 1e-12);
}

TEST_F(PointCloudIo, EqualDirectionsFormOneViewInOrderOfFirstAppearance) {
    const std::string path = file("groups.ply");
    write_text(path,
               "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
               "property float view_x\nproperty float view_y\nproperty float view_z\nend_header\n"
               "0 0 0 0 0 1\n1 0 0 0.6 0.8 0\n2 0 0 0 0 1\n3 0 0 0 0 1\n4 0 0 -1 0 0\n5 0 0 0.6 0.8 0\n"
               "6 0 0 0.6 0.8 -0.5\n7 0 0 0 0 2\n");
    const RangeScan s = read_point_cloud(path);
    // Only z tells views 1 and 3 apart; (0, 0, 2) is another view than (0, 0, 1): the
    // directions are compared as read, bit for bit, before normalisation.
    EXPECT_EQ(s.view, (std::vector<std::int32_t>{0, 1, 0, 0, 2, 1, 3, 4}));
    ASSERT_EQ(s.views.size(), 5u);
    EXPECT_NEAR((s.views[3].direction - Vec3(0.6, 0.8, -0.5).normalized()).norm(), 0.0, 1e-7);
    EXPECT_EQ(s.views[4].direction, Vec3(0, 0, 1));
    EXPECT_NEAR((s.views[0].direction - Vec3(0, 0, 1)).norm(), 0.0, 1e-7);
    EXPECT_NEAR((s.views[1].direction - Vec3(0.6, 0.8, 0)).norm(), 0.0, 1e-7);
    EXPECT_NEAR((s.views[2].direction - Vec3(-1, 0, 0)).norm(), 0.0, 1e-7);
    for (std::size_t i = 0; i < s.size(); ++i) {
        EXPECT_FALSE(s.views[std::size_t(s.view[i])].has_position);
        EXPECT_EQ(s.directions[i], s.views[std::size_t(s.view[i])].direction);
    }
}

TEST_F(PointCloudIo, ReadsAnyPropertyOrderAndFloatOrDoubleBinary) {
    // Binary, float x y z after the normals and an unrelated uchar property.
    const std::string a = file("float_binary.ply");
    std::string bytes =
        "ply\nformat binary_little_endian 1.0\ncomment made by hand\nelement vertex 2\nproperty float nz\n"
        "property uchar red\nproperty float ny\nproperty float nx\nproperty float z\nproperty float y\n"
        "property float x\nend_header\n";
    for (int i = 0; i < 2; ++i) {
        put<float>(bytes, 1.0f);        // nz
        put<unsigned char>(bytes, 200);  // red
        put<float>(bytes, 0.0f);        // ny
        put<float>(bytes, float(i));    // nx
        put<float>(bytes, 0.25f);       // z
        put<float>(bytes, -0.5f);       // y
        put<float>(bytes, 1.5f + float(i));  // x
    }
    write_text(a, bytes);
    const RangeScan s = read_point_cloud(a);
    ASSERT_EQ(s.size(), 2u);
    EXPECT_EQ(s.points[0], Vec3(1.5, -0.5, 0.25));
    EXPECT_EQ(s.points[1], Vec3(2.5, -0.5, 0.25));
    EXPECT_NEAR((s.directions[0] - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((s.directions[1] - Vec3(1, 0, 1).normalized()).norm(), 0.0, 1e-7);

    // Binary, double x y z with float view directions in between and a face element of 0.
    const std::string b = file("double_binary.ply");
    bytes = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty float view_y\n"
            "property double y\nproperty float view_x\nproperty double z\nproperty float view_z\n"
            "element face 0\nproperty list uchar int vertex_indices\nend_header\n";
    const double third = 1.0 / 3.0;
    for (int i = 0; i < 3; ++i) {
        put<double>(bytes, third * i);
        put<float>(bytes, i == 1 ? 1.0f : 0.0f);
        put<double>(bytes, -third);
        put<float>(bytes, 0.0f);
        put<double>(bytes, 7.0);
        put<float>(bytes, i == 1 ? 0.0f : -1.0f);
    }
    write_text(b, bytes);
    const RangeScan t = read_point_cloud(b);
    ASSERT_EQ(t.size(), 3u);
    EXPECT_EQ(t.points[2], Vec3(third * 2, -third, 7.0));  // doubles are read as doubles
    EXPECT_EQ(t.view, (std::vector<std::int32_t>{0, 1, 0}));
    EXPECT_EQ(t.directions[1], Vec3(0, 1, 0));
    EXPECT_EQ(t.directions[2], Vec3(0, 0, -1));
}

TEST_F(PointCloudIo, ScannerPositionWinsOverPerPointDirections) {
    const std::string path = file("both.ply");
    write_text(path,
               "ply\nformat ascii 1.0\ncomment scanner_position 0 0 10\ncomment scan_spacing 0.125\n"
               "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
               "property float view_x\nproperty float view_y\nproperty float view_z\n"
               "property float nx\nproperty float ny\nproperty float nz\nend_header\n"
               "0 0 0 1 0 0 0 1 0\n3 0 6 1 0 0 0 1 0\n");
    const RangeScan s = read_point_cloud(path);
    ASSERT_EQ(s.views.size(), 1u);
    EXPECT_TRUE(s.views[0].has_position);
    EXPECT_EQ(s.views[0].position, Vec3(0, 0, 10));
    EXPECT_EQ(s.view, (std::vector<std::int32_t>{0, 0}));
    EXPECT_NEAR((s.directions[0] - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((s.directions[1] - Vec3(-0.6, 0, 0.8)).norm(), 0.0, 1e-15);
    EXPECT_EQ(s.spacing, 0.125);

    // Without the scanner, view directions win over normals.
    const std::string views = file("views_and_normals.ply");
    write_text(views,
               "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
               "property float nx\nproperty float ny\nproperty float nz\n"
               "property float view_x\nproperty float view_y\nproperty float view_z\nend_header\n"
               "0 0 0 0 1 0 1 0 0\n");
    const RangeScan v = read_point_cloud(views);
    ASSERT_EQ(v.views.size(), 1u);
    EXPECT_EQ(v.view[0], 0);
    EXPECT_EQ(v.directions[0], Vec3(1, 0, 0));
}

TEST_F(PointCloudIo, ReadErrorsNameTheFile) {
    const std::string xyz = "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n";
    const std::string normals = "property float nx\nproperty float ny\nproperty float nz\n";
    const std::string views = "property float view_x\nproperty float view_y\nproperty float view_z\n";
    auto ascii_file = [&](const std::string& name, const std::string& header, const std::string& body) {
        const std::string path = file(name);
        write_text(path, "ply\nformat ascii 1.0\n" + header + "end_header\n" + body);
        return path;
    };
    auto read = [](const std::string& path) { return [path] { read_point_cloud(path); }; };

    const std::string missing = file("missing.ply");
    expect_error(read(missing), missing, {"no such file"});
    const std::string text = file("text.ply");
    write_text(text, "hello\nworld\n");
    expect_error(read(text), text, {"not a PLY file"});
    const std::string garbage = file("garbage.ply");
    write_text(garbage, std::string(100000, '\x01'));
    expect_error(read(garbage), garbage, {"not a PLY file"});
    const std::string no_end = file("no_end.ply");
    write_text(no_end, "ply\nformat ascii 1.0\n" + xyz);
    expect_error(read(no_end), no_end, {"end_header"});

    const std::string empty = ascii_file("empty.ply", "element vertex 0\nproperty float x\nproperty float y\n"
                                                      "property float z\nproperty float nx\nproperty float ny\n"
                                                      "property float nz\n", "");
    expect_error(read(empty), empty, {"no points"});
    const std::string no_vertex = ascii_file("no_vertex.ply", "element thing 1\nproperty float q\n", "1\n");
    expect_error(read(no_vertex), no_vertex, {"no points"});

    const std::string nothing = ascii_file("nothing.ply", xyz, "0 0 0\n1 1 1\n");
    expect_error(read(nothing), nothing,
                 {"the points say nothing of where they were seen from: give nx ny nz normals, view_x view_y view_z "
                  "directions or a 'comment scanner_position X Y Z' header line"});

    const std::string zero_normal = ascii_file("zero_normal.ply", xyz + normals, "0 0 0 0 0 1\n1 1 1 0 0 0\n");
    expect_error(read(zero_normal), zero_normal, {"point 1", "zero"});
    const std::string zero_view = ascii_file("zero_view.ply", xyz + views, "0 0 0 0 0 0\n1 1 1 0 0 1\n");
    expect_error(read(zero_view), zero_view, {"point 0", "zero"});

    const std::string nan_ascii = ascii_file("nan_ascii.ply", xyz + normals, "0 0 0 0 0 1\n1 nan 1 0 0 1\n");
    expect_error(read(nan_ascii), nan_ascii, {"line 12", "nan"});
    const std::string inf_ascii = ascii_file("inf_ascii.ply", xyz + normals, "0 0 0 0 0 inf\n1 1 1 0 0 1\n");
    expect_error(read(inf_ascii), inf_ascii, {"line 11", "inf"});

    // Binary NaN and infinity: in a point, a normal, a view direction.
    auto binary_file = [&](const std::string& name, const std::string& props, const std::vector<float>& values) {
        std::string bytes = "ply\nformat binary_little_endian 1.0\n" + xyz + props + "end_header\n";
        for (float v : values) put<float>(bytes, v);
        write_text(file(name), bytes);
        return file(name);
    };
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const std::string nan_point = binary_file("nan_point.ply", normals, {0, 0, 0, 0, 0, 1, nan, 1, 1, 0, 0, 1});
    expect_error(read(nan_point), nan_point, {"vertex 1", "NaN or infinite 'x'"});
    const std::string inf_normal = binary_file("inf_normal.ply", normals, {0, 0, 0, 0, inf, 1, 1, 1, 1, 0, 0, 1});
    expect_error(read(inf_normal), inf_normal, {"vertex 0", "NaN or infinite 'ny'"});
    const std::string nan_view = binary_file("nan_view.ply", views, {0, 0, 0, 0, 0, 1, 1, 1, 1, nan, 0, 1});
    expect_error(read(nan_view), nan_view, {"vertex 1", "NaN or infinite 'view_x'"});
    const std::string truncated = binary_file("truncated.ply", normals, {0, 0, 0, 0, 0, 1, 1, 1});
    expect_error(read(truncated), truncated, {"declares 2 vertex elements, more than its 32 bytes"});
    const std::string trailing = binary_file("trailing.ply", normals, {0, 0, 0, 0, 0, 1, 1, 1, 1, 0, 0, 1, 7});
    expect_error(read(trailing), trailing, {"4 bytes after the elements"});

    const std::string at_scanner =
        ascii_file("at_scanner.ply", "comment scanner_position 1 1 1\n" + xyz, "0 0 0\n1 1 1\n");
    expect_error(read(at_scanner), at_scanner, {"point 1", "scanner position"});
    const std::string short_scanner =
        ascii_file("short_scanner.ply", "comment scanner_position 1 2\n" + xyz, "0 0 0\n1 1 1\n");
    expect_error(read(short_scanner), short_scanner, {"scanner_position"});
    const std::string nan_scanner =
        ascii_file("nan_scanner.ply", "comment scanner_position 1 nan 2\n" + xyz, "0 0 0\n1 1 1\n");
    expect_error(read(nan_scanner), nan_scanner, {"nan"});
    const std::string two_scanners = ascii_file(
        "two_scanners.ply", "comment scanner_position 1 2 3\ncomment scanner_position 4 5 6\n" + xyz, "0 0 0\n1 1 1\n");
    expect_error(read(two_scanners), two_scanners, {"one file per scanner"});
    for (const char* bad : {"0", "-1", "nan", "inf", "x", "1 2"}) {
        SCOPED_TRACE(bad);
        const std::string spacing =
            ascii_file("spacing.ply", "comment scan_spacing " + std::string(bad) + "\n" + xyz + normals,
                       "0 0 0 0 0 1\n1 1 1 0 0 1\n");
        expect_error(read(spacing), spacing, {"scan_spacing"});
    }

    // Any numeric types (CGAL's reader refused or crashed on these).
    const std::string int_x = ascii_file(
        "int_x.ply", "element vertex 1\nproperty int x\nproperty float y\nproperty float z\n" + normals, "3 0 0 0 0 1\n");
    EXPECT_EQ(read_point_cloud(int_x).points.at(0), Vec3(3, 0, 0));
    const std::string no_z = ascii_file("no_z.ply", "element vertex 1\nproperty float x\nproperty float y\n" + normals,
                                        "0 0 0 0 1\n");
    expect_error(read(no_z), no_z, {"x, y and z"});
    const std::string mixed = ascii_file(
        "mixed.ply", xyz + "property double nx\nproperty double ny\nproperty double nz\n", "0 0 0 0 0 1\n1 1 1 0 0 1\n");
    EXPECT_EQ(read_point_cloud(mixed).directions.at(1), Vec3(0, 0, 1));
    const std::string partial = ascii_file("partial.ply", xyz + "property float nx\nproperty float ny\n",
                                           "0 0 0 0 1\n1 1 1 0 1\n");
    expect_error(read(partial), partial, {"some but not all"});
}

TEST_F(PointCloudIo, WriteRejectsWhatOneFileCannotHoldAndWritesNothing) {
    const std::string path = file("out.ply");
    auto rejected = [&](const RangeScan& scan, const std::vector<std::string>& words) {
        expect_error([&] { write_point_cloud(path, scan); }, path, words);
        EXPECT_FALSE(fs::exists(path));
        EXPECT_FALSE(fs::exists(path + ".part"));
    };
    {
        SCOPED_TRACE("a scanner and an orthographic view");
        RangeScan s = scanner_scan();
        ScanView o;
        o.direction = Vec3(0, 0, 1);
        s.views.push_back(o);
        s.view[3] = 1;
        s.directions[3] = o.direction;
        rejected(s, {"one file per scanner"});
    }
    {
        SCOPED_TRACE("two scanners");
        RangeScan s = scanner_scan();
        RangeScan t = scanner_scan();
        t.views[0].position += Vec3(1, 0, 0);
        for (std::size_t i = 0; i < t.size(); ++i) t.directions[i] = (t.views[0].position - t.points[i]).normalized();
        append_scan(s, t);
        rejected(s, {"one file per scanner"});
    }
    {
        SCOPED_TRACE("points without a view among viewed points");
        RangeScan s = orthographic_scan();
        s.view[5] = -1;
        rejected(s, {"point 5", "no view"});
    }
    {
        SCOPED_TRACE("a point at the scanner position");
        RangeScan s = scanner_scan();
        s.points[4] = s.views[0].position;
        rejected(s, {"point 4", "scanner position"});
    }
    {
        SCOPED_TRACE("a direction that is not its view's");
        RangeScan s = orthographic_scan();
        s.directions[7] = Vec3(1, 0, 0);
        rejected(s, {"point 7"});
    }
    {
        SCOPED_TRACE("a direction that does not point at the scanner");
        RangeScan s = scanner_scan();
        s.directions[2] = -s.directions[2];
        rejected(s, {"point 2"});
    }
    {
        SCOPED_TRACE("invalid scans");
        RangeScan s = normals_scan();
        s.points[3].y() = std::nan("");
        rejected(s, {});
        s = normals_scan();
        s.directions.pop_back();
        rejected(s, {});
        s = normals_scan();
        s.directions[0].setZero();
        rejected(s, {});
        s = orthographic_scan();
        s.view[0] = 9;
        rejected(s, {});
        s = normals_scan();
        s.spacing = -1;
        rejected(s, {});
        rejected(RangeScan{}, {"no points"});
    }
}

TEST_F(PointCloudIo, FailedWriteLeavesTheExistingFileByteIdentical) {
    const std::string path = file("keep.ply");
    write_point_cloud(path, orthographic_scan());
    const std::string before = read_bytes(path);
    ASSERT_FALSE(before.empty());

    RangeScan bad = scanner_scan();
    bad.points[0].x() = std::numeric_limits<double>::infinity();
    expect_error([&] { write_point_cloud(path, bad); }, path);
    EXPECT_EQ(read_bytes(path), before);
    EXPECT_FALSE(fs::exists(path + ".part"));

    // A folder named like the old temporary file is not in the way (temporary names are unique).
    fs::create_directories(path + ".part");
    write_point_cloud(path, normals_scan(), true);
    EXPECT_TRUE(fs::is_directory(path + ".part"));
    fs::remove_all(path + ".part");

    const std::string nowhere = file("no_such_folder/out.ply");
    expect_error([&] { write_point_cloud(nowhere, normals_scan()); }, nowhere, {"cannot write"});
    EXPECT_FALSE(fs::exists(nowhere));

    // A successful write replaces the file.
    write_point_cloud(path, normals_scan());
    EXPECT_NE(read_bytes(path), before);
    EXPECT_TRUE(read_point_cloud(path).views.empty());
}

TEST_F(PointCloudIo, IsPointCloudPlyTellsScansFromMeshesAndSpheres) {
    const std::pair<const char*, RangeScan> scans[] = {
        {"n.ply", normals_scan()}, {"o.ply", orthographic_scan()}, {"s.ply", scanner_scan()}};
    for (const auto& [name, scan] : scans)
        for (const bool ascii : {false, true}) {
            write_point_cloud(file(name), scan, ascii);
            EXPECT_TRUE(is_point_cloud_ply(file(name))) << name << (ascii ? " ascii" : " binary");
        }

    const std::string vertices = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                 "property float nx\nproperty float ny\nproperty float nz\n";
    const std::string mesh = file("mesh.ply");
    write_text(mesh, "ply\nformat ascii 1.0\n" + vertices +
                         "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                         "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n");
    EXPECT_FALSE(is_point_cloud_ply(mesh));
    const std::string no_faces = file("no_faces.ply");
    write_text(no_faces, "ply\r\nformat ascii 1.0\r\n" + vertices +
                             "element face 0\nproperty list uchar int vertex_indices\nend_header\n"
                             "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n");
    EXPECT_TRUE(is_point_cloud_ply(no_faces));
    EXPECT_EQ(read_point_cloud(no_faces).size(), 3u);
    const std::string no_vertices = file("no_vertices.ply");
    write_text(no_vertices, "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                            "property float z\nend_header\n");
    EXPECT_FALSE(is_point_cloud_ply(no_vertices));

    for (const bool ascii : {false, true}) {
        const std::string spheres = file(ascii ? "spheres_ascii.ply" : "spheres.ply");
        write_spheres(spheres, make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {0.5, 0.25}), ascii);
        EXPECT_FALSE(is_point_cloud_ply(spheres)) << (ascii ? "ascii" : "binary");
    }

    const std::string missing = file("missing.ply");
    expect_error([&] { is_point_cloud_ply(missing); }, missing, {"no such file"});
    const std::string text = file("notes.txt");
    write_text(text, "plywood\nend_header\n");
    expect_error([&] { is_point_cloud_ply(text); }, text, {"not a PLY file"});
}

// Fuzzing found: normals and view directions near the top of the double range squared to
// infinity and became zero directions (a scan validate_scan then refused).
TEST_F(PointCloudIo, HugeAndTinyDirectionsNormaliseToUnitVectors) {
    const std::string normals = file("huge_normals.ply");
    write_text(normals,
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
               "property double nx\nproperty double ny\nproperty double nz\nend_header\n"
               "0 0 0 1e200 0 0\n1 0 0 -3e307 4e307 0\n2 0 0 0 0 1e-310\n");
    RangeScan a = read_point_cloud(normals);
    EXPECT_NEAR((a.directions[0] - Vec3(1, 0, 0)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((a.directions[1] - Vec3(-0.6, 0.8, 0)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((a.directions[2] - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
    EXPECT_NO_THROW(validate_scan(a, normals));

    const std::string views = file("huge_views.ply");
    write_text(views,
               "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty double y\nproperty double z\n"
               "property double view_x\nproperty double view_y\nproperty double view_z\nend_header\n"
               "0 0 0 0 1e300 1e300\n");
    const RangeScan b = read_point_cloud(views);
    EXPECT_NEAR((b.views[0].direction - Vec3(0, 1, 1).normalized()).norm(), 0.0, 1e-15);

    // validate_scan on directions given directly (the module's route) normalises them too.
    RangeScan c;
    c.points = {Vec3(0, 0, 0)};
    c.directions = {Vec3(0, 1e300, 0)};
    c.view = {-1};
    validate_scan(c, "scan");
    EXPECT_NEAR((c.directions[0] - Vec3(0, 1, 0)).norm(), 0.0, 1e-15);
}

// Fuzzing found: an element with no properties and a count near 2^64 was a loop of 2^64
// empty steps (a timeout). List counts are integers (a float count is refused in the header)
// and one larger than the file is refused before any item is read.
TEST_F(PointCloudIo, ElementsWithoutPropertiesAndHugeListCountsAreNotLoops) {
    const std::string empty = file("empty_element.ply");
    std::string bytes =
        "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
        "property double z\nproperty double radius\nelement nothing 13358428034712644265\nend_header\n";
    for (const double v : {1.0, 2.0, 3.0, 0.5}) put(bytes, v);
    write_text(empty, bytes);
    const SphereSet s = read_spheres(empty);  // the empty elements take no bytes
    ASSERT_EQ(s.size(), 1u);
    EXPECT_EQ(s.radii[0], 0.5);

    const std::string list = file("huge_list_count.ply");
    bytes = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
            "property double z\nproperty double radius\nproperty list uint int extra\nend_header\n";
    for (const double v : {1.0, 2.0, 3.0, 0.5}) put(bytes, v);
    put(bytes, std::uint32_t(4000000000u));
    write_text(list, bytes);
    try {
        read_spheres(list);
        FAIL() << "a list count of 4e9 in a 200-byte file was read";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(list), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("ends before"), std::string::npos) << e.what();
    }
    write_text(list, std::string(bytes).replace(bytes.find("list uint"), 9, "list float"));
    EXPECT_THROW(read_spheres(list), Error);
}
