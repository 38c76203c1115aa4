// .vdb files the VDB tests write and damage: a folder per process, OpenVDB's own writer, and
// raw bytes read, patched and written back.
#pragma once
#include <unistd.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>

#include "uos/core/volume_grid.h"

namespace uos::test {

/// A folder for the test files, removed at exit.
inline const std::filesystem::path& vdb_temp_dir() {
    struct Dir {
        std::filesystem::path path =
            std::filesystem::temp_directory_path() / ("uos_test_vdb_" + std::to_string(::getpid()));
        Dir() {
            std::filesystem::remove_all(path);
            std::filesystem::create_directories(path);
        }
        ~Dir() {
            std::error_code ec;
            std::filesystem::remove_all(path, ec);
        }
    };
    static const Dir dir;
    return dir.path;
}

/// @p grids (and @p meta) written by openvdb::io::File as @p name in the folder; its path.
inline std::string write_vdb(const std::string& name, const openvdb::GridPtrVec& grids,
                             const openvdb::MetaMap& meta = openvdb::MetaMap(),
                             std::uint32_t compression = openvdb::io::COMPRESS_ACTIVE_MASK) {
    init_openvdb();
    const std::string path = (vdb_temp_dir() / name).string();
    openvdb::io::File file(path);
    file.setCompression(compression);
    file.write(grids, meta);
    file.close();
    return path;
}

inline std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// @p bytes written as @p name in the folder; its path.
inline std::string write_bytes(const std::string& name, const std::string& bytes) {
    const std::string path = (vdb_temp_dir() / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

/// @p value's bytes over @p bytes at @p at.
template <typename T>
void patch(std::string& bytes, std::uint64_t at, T value) {
    std::memcpy(bytes.data() + at, &value, sizeof(T));
}

}  // namespace uos::test
