/// @file vdb_layout.cpp
/// @brief Reads a .vdb file's structure (OpenVDB's io::Archive header, MetaMap and
/// GridDescriptor layouts) with every length checked against the bytes left.
#include "vdb_layout.h"

#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/openvdb.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "uos/error.h"
#include "uos/volume_grid.h"

namespace uos {

namespace {

constexpr std::int64_t VDB_MAGIC = 0x56444220;
constexpr std::uint32_t OLDEST_VERSION = 221;     // OPENVDB_FILE_VERSION_FLOAT_FRUSTUM_BBOX
constexpr std::uint32_t PER_GRID_COMPRESSION = 222;  // OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION
constexpr const char* HALF_SUFFIX = "_HalfFloat";

/// Little-endian reads from a file, each checked against the bytes left before @c limit.
class Reader {
public:
    Reader(const std::string& path, std::uint64_t size) : path_(path), limit_(size) {
        in_.open(path, std::ios::binary);
        if (!in_) fail("cannot open the file");
    }

    [[noreturn]] void fail(const std::string& what) const { throw Error(path_ + ": " + what); }

    std::uint64_t pos() const { return pos_; }
    std::uint64_t left() const { return limit_ > pos_ ? limit_ - pos_ : 0; }
    void set_limit(std::uint64_t limit) { limit_ = limit; }

    void need(std::uint64_t n, const std::string& what) const {
        if (n > left())
            fail(what + " needs " + std::to_string(n) + " bytes but " + std::to_string(left()) +
                 " are left");
    }

    void bytes(char* out, std::uint64_t n, const std::string& what) {
        need(n, what);
        if (n > 0 && !in_.read(out, std::streamsize(n))) fail("cannot read " + what);
        pos_ += n;
    }

    template <typename T>
    T value(const std::string& what) {
        char raw[sizeof(T)];
        bytes(raw, sizeof(T), what);
        T v;
        std::memcpy(&v, raw, sizeof(T));  // the files are little-endian, like the hosts
        return v;
    }

    std::string string(const std::string& what) {
        const auto n = value<std::uint32_t>("the length of " + what);
        if (n > left())
            fail(what + " claims " + std::to_string(n) + " bytes but " + std::to_string(left()) +
                 " are left");
        std::string s(n, '\0');
        bytes(s.data(), n, what);
        return s;
    }

    void skip(std::uint64_t n, const std::string& what) {
        need(n, what);
        seek(pos_ + n);
    }

    void seek(std::uint64_t to) {
        in_.clear();
        in_.seekg(std::streamoff(to));
        if (!in_) fail("cannot seek to byte " + std::to_string(to));
        pos_ = to;
    }

private:
    std::string path_;
    std::ifstream in_;
    std::uint64_t limit_ = 0, pos_ = 0;
};

std::string shown(const std::string& s) { return "'" + openvdb::io::GridDescriptor::nameAsString(s) + "'"; }

/// A MetaMap (MetaMap::readMeta, Metadata::read): count, then name, type name, size, value.
void read_meta_map(Reader& r, const std::string& where,
                   std::vector<std::pair<std::uint64_t, std::uint64_t>>* delayed_load) {
    const auto count = r.value<std::int32_t>("the entry count of " + where);
    // Each entry holds at least two string lengths and a size.
    if (count < 0 || std::uint64_t(count) > r.left() / 12)
        r.fail(where + " claims " + std::to_string(count) + " entries but " +
               std::to_string(r.left()) + " bytes are left");
    for (std::int32_t i = 0; i < count; ++i) {
        const std::uint64_t begin = r.pos();
        const std::string name = r.string("the name of entry " + std::to_string(i) + " of " + where);
        const std::string type = r.string("the type of metadata " + shown(name));
        const auto size = r.value<std::uint32_t>("the size of metadata " + shown(name));
        if (size > r.left())
            r.fail("metadata " + shown(name) + " claims " + std::to_string(size) + " bytes but " +
                   std::to_string(r.left()) + " are left");
        // Fixed-size types are read as sizeof(value) whatever the stored size says.
        if (openvdb::Metadata::isRegisteredType(type)) {
            const auto expected = openvdb::Metadata::createMetadata(type)->size();
            if (expected > 0 && expected != size)
                r.fail("metadata " + shown(name) + " of type " + type + " claims " +
                       std::to_string(size) + " bytes instead of " + std::to_string(expected));
        }
        r.skip(size, "metadata " + shown(name));
        if (delayed_load && type == openvdb::io::DelayedLoadMetadata::staticTypeName())
            delayed_load->emplace_back(begin, r.pos());
    }
}

}  // namespace

VdbLayout read_vdb_layout(const std::string& path) {
    init_openvdb();  // the metadata and grid type registries
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(path + ": no such file");
    const auto size = fs::file_size(path, ec);
    if (ec) throw Error(path + ": cannot read the file size (" + ec.message() + ")");

    VdbLayout out;
    out.file_size = size;
    Reader r(path, size);

    // The header (io::Archive::readHeader).
    if (size < 8 || r.value<std::int64_t>("the magic number") != VDB_MAGIC)
        r.fail("not a VDB file (no VDB magic number)");
    out.file_version = r.value<std::uint32_t>("the file format version");
    if (out.file_version < OLDEST_VERSION)
        r.fail("VDB file format version " + std::to_string(out.file_version) + " is older than " +
               std::to_string(OLDEST_VERSION) +
               " (OpenVDB 2.x); write it again with a newer OpenVDB (Blender, Houdini)");
    r.value<std::uint32_t>("the library major version");
    r.value<std::uint32_t>("the library minor version");
    if (r.value<char>("the grid offsets flag") == 0)
        r.fail("a streamed VDB file (without grid offsets) is not supported; save it as a file");
    if (out.file_version < PER_GRID_COMPRESSION) r.value<char>("the compression flag");
    r.skip(36, "the file UUID");

    out.file_meta_begin = r.pos();
    read_meta_map(r, "the file metadata", nullptr);
    out.header_end = r.pos();

    // The grids: each descriptor is followed by its grid (io::File::readGridDescriptors).
    const auto count = r.value<std::int32_t>("the grid count");
    // A descriptor holds at least three string lengths and three offsets.
    if (count < 0 || std::uint64_t(count) > r.left() / 36)
        r.fail("the file claims " + std::to_string(count) + " grids but " +
               std::to_string(r.left()) + " bytes are left");
    for (std::int32_t i = 0; i < count; ++i) {
        VdbGridLayout g;
        g.begin = r.pos();
        g.unique_name = r.string("the name of grid " + std::to_string(i));
        const std::string q = shown(g.unique_name);
        g.name = openvdb::io::GridDescriptor::stripSuffix(g.unique_name);
        g.type = r.string("the type of grid " + q);
        const std::size_t half = std::strlen(HALF_SUFFIX);
        if (g.type.size() >= half && g.type.compare(g.type.size() - half, half, HALF_SUFFIX) == 0)
            g.type.resize(g.type.size() - half);
        g.instance_parent = r.string("the instance parent of grid " + q);
        const auto grid_pos = r.value<std::int64_t>("the offsets of grid " + q);
        const auto block_pos = r.value<std::int64_t>("the offsets of grid " + q);
        const auto end_pos = r.value<std::int64_t>("the offsets of grid " + q);
        g.descriptor_end = r.pos();
        // io::File writes no data offset (0) for an instance: its tree is its parent's.
        const bool no_data = block_pos == 0 && !g.instance_parent.empty();
        if (grid_pos < std::int64_t(g.descriptor_end) || (!no_data && block_pos < grid_pos) ||
            end_pos < (no_data ? grid_pos : block_pos) || std::uint64_t(end_pos) > size)
            r.fail("grid " + q + " claims bytes " + std::to_string(grid_pos) + ", " +
                   std::to_string(block_pos) + " and " + std::to_string(end_pos) +
                   " (grid, data, end), out of order or past the file's " + std::to_string(size));
        g.grid_pos = std::uint64_t(grid_pos);
        g.end = std::uint64_t(end_pos);

        // Its compression flags, metadata and transform type, all within the grid's bytes.
        r.seek(g.grid_pos);
        r.set_limit(g.end);
        if (out.file_version >= PER_GRID_COMPRESSION) r.value<std::uint32_t>("the compression of grid " + q);
        g.meta_begin = r.pos();
        read_meta_map(r, "the metadata of grid " + q, &g.delayed_load_meta);
        g.meta_end = r.pos();
        r.string("the transform type of grid " + q);
        r.set_limit(size);

        r.seek(g.end);
        out.grids.push_back(std::move(g));
    }
    return out;
}

}  // namespace uos
