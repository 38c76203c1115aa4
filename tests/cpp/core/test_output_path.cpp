// Output paths (uos/core/output_path.h): the checks name the path and what is wrong, and a
// replacement through a temporary file leaves the old file as it was on any failure, keeps its
// permission bits, follows a symbolic link, and leaves no temporary file behind.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "test_files.h"
#include "uos/core/error.h"
#include "uos/core/output_path.h"

namespace uos {
namespace {

namespace fs = std::filesystem;

using test::TempDir;  // a fresh folder per test

/// The entries of @p dir other than @p except (temporary files left behind show up here).
std::size_t others(const TempDir& dir, const std::string& except) {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir.path)) n += e.path().filename() != except;
    return n;
}

std::string read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

/// The message of the Error check_output_path throws ("" when it throws none).
std::string refusal(const std::string& path, OutputKind kind) {
    try {
        check_output_path(path, kind);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(OutputPath, ExtensionsByKindWithoutRegardToCase) {
    const TempDir dir;
    const std::string ply = (dir.path / "a.ply").string(), upper = (dir.path / "a.PLY").string();
    EXPECT_EQ(refusal(ply, OutputKind::Spheres), "");
    EXPECT_EQ(refusal(upper, OutputKind::Spheres), "");
    EXPECT_EQ(refusal((dir.path / "a.stl").string(), OutputKind::Mesh), "");
    EXPECT_EQ(refusal((dir.path / "a.yml").string(), OutputKind::Yaml), "");
    const std::string wrong = (dir.path / "a.obj").string();
    const std::string m = refusal(wrong, OutputKind::Spheres);
    EXPECT_NE(m.find(wrong), std::string::npos) << m;   // names the path
    EXPECT_NE(m.find(".ply"), std::string::npos) << m;  // and the extensions it takes
    for (OutputKind k : {OutputKind::Spheres, OutputKind::Mesh, OutputKind::PointCloud, OutputKind::Volume,
                         OutputKind::Table, OutputKind::Urdf, OutputKind::Yaml, OutputKind::Mjcf, OutputKind::Json}) {
        ASSERT_FALSE(output_extensions(k).empty());
        for (const auto& e : output_extensions(k)) {
            EXPECT_EQ(e.front(), '.');
            EXPECT_EQ(refusal((dir.path / ("x" + e)).string(), k), "") << e;
        }
    }
    EXPECT_EQ(others(dir, ""), 0u);  // checking creates nothing
}

TEST(OutputPath, FoldersMissingFoldersAndEmptyPathsAreRefused) {
    const TempDir dir;
    fs::create_directories(dir.path / "sub.ply");
    const std::string folder = (dir.path / "sub.ply").string(), missing = (dir.path / "no" / "a.ply").string();
    EXPECT_NE(refusal(folder, OutputKind::Spheres).find(folder), std::string::npos);
    EXPECT_NE(refusal(missing, OutputKind::Spheres).find(missing), std::string::npos);
    EXPECT_NE(refusal("", OutputKind::Spheres), "");
}

TEST(OutputPath, ReplacementKeepsTheOldFileOnFailureAndLeavesNoTemporaryFile) {
    const TempDir dir;
    const fs::path out = dir.path / "a.ply";
    write_text(out, "old");
    ::chmod(out.c_str(), 0640);
    std::string temp_seen;
    // A writer that fails: an Error naming the path, the old file as it was.
    try {
        replace_output_file(out.string(), OutputKind::Spheres, [&](const std::string& temp) {
            temp_seen = temp;
            write_text(temp, "half");
            return false;
        });
        ADD_FAILURE() << "a failed write was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(out.string()), std::string::npos) << e.what();
    }
    EXPECT_NE(temp_seen, out.string());                               // it wrote elsewhere
    EXPECT_EQ(fs::path(temp_seen).parent_path(), out.parent_path());  // beside the file
    EXPECT_EQ(read(out), "old");
    EXPECT_EQ(others(dir, "a.ply"), 0u);
    // A writer that throws: the exception comes through unchanged, the old file stays.
    EXPECT_THROW(replace_output_file(out.string(), OutputKind::Spheres,
                                     [&](const std::string& temp) -> bool {
                                         write_text(temp, "half");
                                         throw std::runtime_error("disk full");
                                     }),
                 std::runtime_error);
    EXPECT_EQ(read(out), "old");
    EXPECT_EQ(others(dir, "a.ply"), 0u);
    // A writer that succeeds: the new content, with the old file's permission bits.
    replace_output_file(out.string(), OutputKind::Spheres, [&](const std::string& temp) {
        write_text(temp, "new");
        return true;
    });
    EXPECT_EQ(read(out), "new");
    EXPECT_EQ(fs::status(out).permissions() & fs::perms::all, fs::perms(0640));
    EXPECT_EQ(others(dir, "a.ply"), 0u);
}

TEST(OutputPath, ASymbolicLinkIsFollowedAndStays) {
    const TempDir dir;
    const fs::path target = dir.path / "target.ply", link = dir.path / "link.ply";
    write_text(target, "old");
    fs::create_symlink(target, link);
    replace_output_file(link.string(), OutputKind::Spheres, [&](const std::string& temp) {
        write_text(temp, "new");
        return true;
    });
    EXPECT_TRUE(fs::is_symlink(link));
    EXPECT_EQ(read(target), "new");
    EXPECT_EQ(others(dir, "target.ply"), 1u);  // the link, and no temporary file
}

TEST(OutputPath, ACharacterDeviceIsWrittenInPlace) {
    ASSERT_TRUE(fs::is_character_file("/dev/null"));
    EXPECT_EQ(refusal("/dev/null", OutputKind::Spheres), "");  // one format: no extension needed
    std::string given;
    replace_output_file("/dev/null", OutputKind::Spheres, [&](const std::string& path) {
        given = path;
        return true;
    });
    EXPECT_EQ(given, "/dev/null");
}

}  // namespace
}  // namespace uos
