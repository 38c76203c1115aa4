// Files the tests write: a folder of its own per test, named after the test and the process
// (so parallel ctest runs do not meet), made empty on entry and removed on exit; and the bytes
// of binary values in either byte order.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <utility>

namespace uos::test {

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "setup";
        std::replace(test.begin(), test.end(), '/', '_');  // parameterised tests' names have slashes
        path = std::filesystem::temp_directory_path() / ("uos-" + std::to_string(::getpid()) + "-" + test);
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;  // a test may have made the folder read-only
        std::filesystem::permissions(path, std::filesystem::perms::owner_all, std::filesystem::perm_options::add, ec);
        std::filesystem::remove_all(path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    /// The path of @p name in the folder.
    std::string file(const std::string& name) const { return (path / name).string(); }
    /// Writes @p bytes to the file @p name in the folder; its path.
    std::string write(const std::string& name, const std::string& bytes) const {
        std::ofstream(path / name, std::ios::binary) << bytes;
        return file(name);
    }
    /// How many entries the folder has (temporary files left behind show up here).
    std::size_t entries() const {
        std::size_t n = 0;
        for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(path)) ++n;
        return n;
    }
};

/// @p v's bytes appended to @p out, in big-endian order when @p big.
template <class T>
void put(std::string& out, T v, bool big = false) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    const std::uint16_t one = 1;
    const bool host_little = *reinterpret_cast<const unsigned char*>(&one) == 1;
    if (big == host_little)
        for (std::size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(b[k], b[sizeof(T) - 1 - k]);
    out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

}  // namespace uos::test
