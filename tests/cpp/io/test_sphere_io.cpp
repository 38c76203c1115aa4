// Sphere files (uos/io/sphere_io.h): write_spheres and read_spheres round trip a sphere set as
// floats in ascii and binary; files with double (or other) types and extra properties or
// elements are read; bad files are an Error naming the file; a failed write leaves an existing
// file byte for byte as it was.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "test_files.h"
#include "test_errors.h"
#include "uos/core/error.h"
#include "uos/io/sphere_io.h"

namespace uos {
namespace {

namespace fs = std::filesystem;

using test::TempDir;  // a fresh folder per test

void write_bytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

std::string read_bytes(const std::string& path) {
    std::ifstream is(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>());
}

using test::put;

using test::error_of;

/// read_spheres(@p path) throws an Error starting with "PATH: " (or @p prefix after the
/// path) and holding @p part.
void expect_read_error(const std::string& path, const std::string& prefix, const std::string& part) {
    const std::string what = error_of([&] { read_spheres(path); });
    EXPECT_EQ(what.rfind(path + ": " + prefix, 0), 0u) << what;
    EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
}

SphereSet random_spheres(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> c(-100.0, 100.0), r(0.001, 5.0);
    std::vector<Vec3> centers;
    std::vector<double> radii;
    for (int i = 0; i < n; ++i) {
        centers.emplace_back(c(rng), c(rng), c(rng));
        radii.push_back(r(rng));
    }
    return make_sphere_set(centers, radii);
}

/// @p read holds @p written's spheres, in order, each value rounded to a float.
void expect_equal_as_float(const SphereSet& read, const SphereSet& written) {
    ASSERT_EQ(read.size(), written.size());
    ASSERT_EQ(read.centers.rows(), written.centers.rows());
    for (Eigen::Index i = 0; i < written.radii.size(); ++i) {
        for (int k = 0; k < 3; ++k)
            ASSERT_EQ(read.centers(i, k), double(float(written.centers(i, k)))) << "sphere " << i << " axis " << k;
        ASSERT_EQ(read.radii[i], double(float(written.radii[i]))) << "sphere " << i;
    }
}

TEST(SphereIo, BinaryAndAsciiRoundTripKeepEveryValueAsAFloat) {
    const TempDir dir;
    const SphereSet s = random_spheres(300, 7);
    // The random values are not floats: the test would pass trivially if they were.
    ASSERT_NE(s.radii[0], double(float(s.radii[0])));
    const std::string bin = dir.file("b.ply"), txt = dir.file("a.ply");
    write_spheres(bin, s);
    write_spheres(txt, s, true);
    EXPECT_NE(read_bytes(bin).find("format binary_little_endian 1.0"), std::string::npos);
    EXPECT_NE(read_bytes(txt).find("format ascii 1.0"), std::string::npos);
    expect_equal_as_float(read_spheres(bin), s);
    expect_equal_as_float(read_spheres(txt), s);
    EXPECT_EQ(dir.entries(), 2u);  // no temporary file left behind
    // Written again from what was read, the binary file is the same bytes.
    const std::string again = dir.file("c.ply");
    write_spheres(again, read_spheres(bin));
    EXPECT_EQ(read_bytes(again), read_bytes(bin));
}

TEST(SphereIo, AnEmptySetRoundTrips) {
    const TempDir dir;
    for (bool ascii : {false, true}) {
        const std::string p = dir.file(ascii ? "a.ply" : "b.ply");
        write_spheres(p, SphereSet{}, ascii);
        const SphereSet r = read_spheres(p);
        EXPECT_EQ(r.size(), 0u);
        EXPECT_EQ(r.centers.rows(), 0);
    }
}

TEST(SphereIo, DoubleTypedFilesWithExtraPropertiesAndElementsAreRead) {
    const TempDir dir;
    // Doubles that no float holds, other properties between and after x, y, z and radius, an
    // element before the vertices and one with a list after them.
    const std::string txt = dir.file("double.ply");
    write_bytes(txt,
                "ply\nformat ascii 1.0\ncomment made by hand\n"
                "element camera 1\nproperty float fov\n"
                "element vertex 3\nproperty double x\nproperty uchar red\nproperty double y\nproperty double z\n"
                "property double radius\nproperty float confidence\n"
                "element face 1\nproperty list uchar int vertex_indices\n"
                "end_header\n"
                "45.5\n"
                "0.1 255 -0.2 0.3 0.7 1\n"
                "1e-300 0 12345.678901234567 -7 2.5 0.5\n"
                "-3.3333333333333335 17 0 0 0 0\n"
                "3 0 1 2\n");
    const SphereSet a = read_spheres(txt);
    ASSERT_EQ(a.size(), 3u);
    EXPECT_EQ(a.centers(0, 0), 0.1);
    EXPECT_EQ(a.centers(0, 1), -0.2);
    EXPECT_EQ(a.centers(0, 2), 0.3);
    EXPECT_EQ(a.radii[0], 0.7);
    EXPECT_EQ(a.centers(1, 0), 1e-300);
    EXPECT_EQ(a.centers(1, 1), 12345.678901234567);
    EXPECT_EQ(a.centers(1, 2), -7.0);
    EXPECT_EQ(a.radii[1], 2.5);
    EXPECT_EQ(a.centers(2, 0), -3.3333333333333335);
    EXPECT_EQ(a.radii[2], 0.0);  // a zero radius is not negative: read

    // The same in binary of both byte orders, with mixed types (double, float, int, short).
    for (bool big : {false, true}) {
        SCOPED_TRACE(big ? "big endian" : "little endian");
        const std::string p = dir.file(big ? "be.ply" : "le.ply");
        std::string bytes = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                            " 1.0\nelement vertex 2\nproperty float32 nx\nproperty double x\nproperty float y\n"
                            "property int z\nproperty uchar alpha\nproperty float64 radius\n"
                            "element edge 2\nproperty list uchar uint ends\nend_header\n";
        const double x[2] = {0.1, -1e10}, r[2] = {1.0 / 3.0, 4.0};
        const float y[2] = {0.25f, -8.5f};
        const std::int32_t z[2] = {-2, 2000000000};
        for (int i = 0; i < 2; ++i) {
            put<float>(bytes, 9.f, big);
            put<double>(bytes, x[i], big);
            put<float>(bytes, y[i], big);
            put<std::int32_t>(bytes, z[i], big);
            put<std::uint8_t>(bytes, 200, big);
            put<double>(bytes, r[i], big);
        }
        for (int e = 0; e < 2; ++e) {
            put<std::uint8_t>(bytes, 2, big);
            put<std::uint32_t>(bytes, 0, big);
            put<std::uint32_t>(bytes, 1, big);
        }
        write_bytes(p, bytes);
        const SphereSet b = read_spheres(p);
        ASSERT_EQ(b.size(), 2u);
        for (int i = 0; i < 2; ++i) {
            EXPECT_EQ(b.centers(i, 0), x[i]);
            EXPECT_EQ(b.centers(i, 1), double(y[i]));
            EXPECT_EQ(b.centers(i, 2), double(z[i]));
            EXPECT_EQ(b.radii[i], r[i]);
        }
    }
}

TEST(SphereIo, BadFilesAreAnErrorNamingTheFile) {
    const TempDir dir;
    const std::string header = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                               "property float z\nproperty float radius\nend_header\n";  // 8 lines
    // Missing, a folder, not a PLY.
    expect_read_error(dir.file("missing.ply"), "", "no such file");
    fs::create_directories(dir.file("folder.ply"));
    expect_read_error(dir.file("folder.ply"), "", "folder");
    const std::string off = dir.file("off.ply");
    write_bytes(off, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    expect_read_error(off, "", "not a PLY file");
    const std::string cut_header = dir.file("cut_header.ply");
    write_bytes(cut_header, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
    expect_read_error(cut_header, "", "no end_header line");
    // No radius (and no z): the property is named.
    const std::string no_radius = dir.file("no_radius.ply");
    write_bytes(no_radius, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                           "property float z\nend_header\n0 0 0\n");
    expect_read_error(no_radius, "", "no 'radius' property");
    const std::string no_z = dir.file("no_z.ply");
    write_bytes(no_z, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                      "property float radius\nend_header\n0 0 1\n");
    expect_read_error(no_z, "", "no 'z' property");
    const std::string no_vertex = dir.file("no_vertex.ply");
    write_bytes(no_vertex, "ply\nformat ascii 1.0\nelement sphere 1\nproperty float x\nend_header\n0\n");
    expect_read_error(no_vertex, "", "no vertex element");
    // NaN and infinite values: in ascii the line, in binary the sphere and the property.
    for (const char* word : {"nan", "inf", "-inf", "1e999"}) {
        const std::string p = dir.file(std::string("ascii_") + word + ".ply");
        write_bytes(p, header + "0 0 0 1\n0 0 0 " + word + "\n");
        expect_read_error(p, "line 10: ", "'" + std::string(word) + "' is not a finite number");
    }
    for (const auto& [k, v] : std::vector<std::pair<int, float>>{{1, std::numeric_limits<float>::quiet_NaN()},
                                                                  {3, std::numeric_limits<float>::infinity()}}) {
        const std::string p = dir.file("binary_" + std::to_string(k) + ".ply");
        std::string bytes = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
                            "property float y\nproperty float z\nproperty float radius\nend_header\n";
        for (int i = 0; i < 8; ++i) put<float>(bytes, i == 4 + k ? v : 1.f);
        write_bytes(p, bytes);
        const char* names[] = {"x", "y", "z", "radius"};
        expect_read_error(p, "vertex 1 has a NaN or infinite '" + std::string(names[k]) + "'", "");
    }
    // A negative radius: the sphere is named.
    const std::string negative = dir.file("negative.ply");
    write_bytes(negative, header + "0 0 0 1\n5 5 5 -0.5\n");
    expect_read_error(negative, "sphere 1 has a negative radius", "");
    // Truncated binary: one byte short, or a whole sphere short, of the three declared.
    const std::string whole = dir.file("whole.ply");
    write_spheres(whole, make_sphere_set({Vec3(1, 2, 3), Vec3(4, 5, 6), Vec3(7, 8, 9)}, {1, 2, 3}));
    const std::string bytes = read_bytes(whole);
    ASSERT_EQ(read_spheres(whole).size(), 3u);
    for (std::size_t cut : {std::size_t(1), std::size_t(16)}) {
        const std::string p = dir.file("cut" + std::to_string(cut) + ".ply");
        write_bytes(p, bytes.substr(0, bytes.size() - cut));
        expect_read_error(p, "", "3 vertex elements");
    }
    // A count too small: the data after the declared spheres is refused, not dropped.
    const std::string extra = dir.file("extra.ply");
    write_bytes(extra, bytes + std::string(16, '\0'));
    expect_read_error(extra, "16 bytes after the elements the header declares", "");
    const std::string extra_line = dir.file("extra_line.ply");
    write_bytes(extra_line, header + "0 0 0 1\n1 1 1 1\n2 2 2 2\n");
    expect_read_error(extra_line, "line 11: ", "data after the elements");
}

TEST(SphereIo, AFailedWriteLeavesTheExistingFileByteIdentical) {
    const TempDir dir;
    const std::string p = dir.file("spheres.ply");
    write_spheres(p, random_spheres(20, 3));
    const std::string before = read_bytes(p);
    ASSERT_GT(before.size(), 20u * 16u);
    const SphereSet other = random_spheres(5, 4);
    // Spheres that cannot be written: nothing is written.
    SphereSet nan = other;
    nan.centers(2, 1) = std::numeric_limits<double>::quiet_NaN();
    std::string what = error_of([&] { write_spheres(p, nan); });
    EXPECT_EQ(what.rfind(p + ": sphere 2 has a NaN or infinite value", 0), 0u) << what;
    SphereSet negative = other;
    negative.radii[4] = -1;
    what = error_of([&] { write_spheres(p, negative, true); });
    EXPECT_EQ(what.rfind(p + ": sphere 4 has a negative radius", 0), 0u) << what;
    EXPECT_EQ(read_bytes(p), before);
    // A read-only file is refused (even for root, who could write it).
    ASSERT_EQ(::chmod(p.c_str(), 0444), 0);
    what = error_of([&] { write_spheres(p, other); });
    EXPECT_NE(what.find(p), std::string::npos) << what;
    EXPECT_NE(what.find("read-only"), std::string::npos) << what;
    ASSERT_EQ(::chmod(p.c_str(), 0644), 0);
    EXPECT_EQ(read_bytes(p), before);
    // Into a missing folder: refused, nothing created.
    const std::string lost = dir.file("missing/spheres.ply");
    what = error_of([&] { write_spheres(lost, other); });
    EXPECT_NE(what.find(lost), std::string::npos) << what;
    EXPECT_NE(what.find("does not exist"), std::string::npos) << what;
    EXPECT_FALSE(fs::exists(dir.path / "missing"));
    // Not a sphere file's extension, over an existing file of that name: refused, untouched.
    const std::string obj = dir.file("spheres.obj");
    write_bytes(obj, before);
    what = error_of([&] { write_spheres(obj, other); });
    EXPECT_EQ(what.rfind(obj + ": unknown extension", 0), 0u) << what;
    EXPECT_EQ(read_bytes(obj), before);
    EXPECT_EQ(read_bytes(p), before);
    EXPECT_EQ(dir.entries(), 2u);  // the two files, no temporary file
    // A write that succeeds does replace it.
    write_spheres(p, other);
    expect_equal_as_float(read_spheres(p), other);
}

TEST(SphereIo, AFiniteValueBeyondFloatRangeIsRefused) {
    // The file holds floats: 1e39 would be written as inf, which read_spheres refuses.
    const TempDir dir;
    for (bool ascii : {false, true}) {
        for (int k = 0; k < 4; ++k) {
            SCOPED_TRACE(std::string(ascii ? "ascii" : "binary") + ", value " + std::to_string(k));
            const std::string p = dir.file("big" + std::to_string(k) + (ascii ? "a" : "b") + ".ply");
            SphereSet s = make_sphere_set({Vec3(0, 0, 0), Vec3(1, 2, 3)}, {1.0, 2.0});
            if (k < 3) s.centers(1, k) = -1e39;
            else s.radii[1] = 1e39;
            try {
                write_spheres(p, s, ascii);
                ADD_FAILURE() << "written";
            } catch (const Error& e) {
                EXPECT_EQ(std::string(e.what()).rfind(p + ": sphere 1 has a value beyond the range of a float", 0), 0u)
                    << e.what();
                const std::string field = k < 3 ? std::string(1, "xyz"[k]) + " = -1e+39" : "r = 1e+39";
                EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
            }
            EXPECT_FALSE(fs::exists(p));
        }
    }
    EXPECT_EQ(dir.entries(), 0u);
}

}  // namespace
}  // namespace uos
