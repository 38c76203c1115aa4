/// @file vdb_layout.cpp
/// @brief Reads a .vdb file's structure (OpenVDB's io::Archive header, MetaMap and
/// GridDescriptor layouts) with every length checked against the bytes left, and walks
/// the transform and tree of float and double grids the same way.
#include "core/vdb_layout.h"

#include <openvdb/io/Compression.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/openvdb.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "uos/core/error.h"
#include "uos/core/volume_grid.h"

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
        // A bool is read as a C++ bool: any byte but 0 or 1 is undefined behaviour (UBSan).
        if (type == openvdb::BoolMetadata::staticTypeName() && size == 1) {
            if (r.value<std::uint8_t>("metadata " + shown(name)) > 1)
                r.fail("metadata " + shown(name) + " of type bool holds a byte that is neither 0 nor 1");
        } else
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
    std::uint32_t file_compression = 0;  // io::Archive::readHeader: zip or none before 222
    if (out.file_version < PER_GRID_COMPRESSION)
        file_compression = r.value<char>("the compression flag") != 0 ? openvdb::io::COMPRESS_ZIP : 0;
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
        if (g.type.size() >= half && g.type.compare(g.type.size() - half, half, HALF_SUFFIX) == 0) {
            g.type.resize(g.type.size() - half);
            g.half_float = true;
        }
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
        g.compression = out.file_version >= PER_GRID_COMPRESSION
                            ? r.value<std::uint32_t>("the compression of grid " + q)
                            : file_compression;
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

namespace {

/// io::readCompressedValues' per-node metadata byte (io/Compression.h).
enum : std::int8_t {
    NO_MASK_AND_ONE_INACTIVE_VAL = 2,
    MASK_AND_NO_INACTIVE_VALS = 3,
    MASK_AND_ONE_INACTIVE_VAL = 4,
    MASK_AND_TWO_INACTIVE_VALS = 5,
    NO_MASK_AND_ALL_VALS = 6,
};
constexpr std::uint64_t BLOSC_HEADER = 16;  // blosc1: ..., nbytes at 4, blocksize at 8, cbytes at 12
constexpr std::uint64_t LEAF_MASK = 64;     // NodeMask<3>: 512 bits

std::uint64_t count_on(const char* p, std::uint64_t bytes) {
    std::uint64_t n = 0;
    for (std::uint64_t i = 0; i < bytes; i += 8) {
        std::uint64_t w;
        std::memcpy(&w, p + i, 8);
        n += std::uint64_t(__builtin_popcountll(w));
    }
    return n;
}

std::uint32_t le32(const char* p) {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

/// A float or double grid's transform and tree in memory, walked as io::Stream reads them
/// (Transform::read, Tree/RootNode/InternalNode/LeafNode readTopology and readBuffers,
/// io::readCompressedValues, unzipFromStream, bloscFromStream).
class TreeWalk {
public:
    TreeWalk(const std::string& path, const VdbLayout& layout, const VdbGridLayout& g, const char* bytes,
             std::uint64_t value_size)
        : prefix_(path + ": grid " + shown(g.unique_name) + ": "), data_(bytes),
          size_(g.end - g.meta_end), base_(g.meta_end), version_(layout.file_version),
          compression_(g.compression), half_(g.half_float), value_size_(value_size) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw Error(prefix_ + what + " (at byte " + std::to_string(base_ + pos_) + ")");
    }
    std::uint64_t left() const { return size_ - pos_; }
    std::uint64_t pos() const { return base_ + pos_; }
    const char* here() const { return data_ + pos_; }

    void need(std::uint64_t n, const char* what) const {
        if (n > left())
            fail(std::string(what) + " needs " + std::to_string(n) + " bytes but " +
                 std::to_string(left()) + " are left: its data ends early (a damaged file?)");
    }
    void skip(std::uint64_t n, const char* what) {
        need(n, what);
        pos_ += n;
    }
    template <typename T>
    T value(const char* what) {
        need(sizeof(T), what);
        T v;
        std::memcpy(&v, data_ + pos_, sizeof(T));
        pos_ += sizeof(T);
        return v;
    }
    /// A count of items of at least @p min_bytes each, checked against the bytes left.
    void check_count(std::uint64_t count, std::uint64_t min_bytes, const char* what) const {
        if (count > left() / min_bytes)
            fail(std::string(what) + ": " + std::to_string(count) + " of at least " +
                 std::to_string(min_bytes) + " bytes each, but " + std::to_string(left()) +
                 " bytes are left in the grid");
    }

    /// Transform::read: the map type, then the map (MapBase::read of each type in math/Maps.h).
    void transform(int depth = 0) {
        const auto n = value<std::uint32_t>("the length of the transform type");
        need(n, "the transform type");
        const std::string type(here(), n);
        pos_ += n;
        if (type == "AffineMap" || type == "UnitaryMap") skip(128, "the transform matrix");
        else if (type == "ScaleMap" || type == "UniformScaleMap") skip(5 * 24, "the transform scale");
        else if (type == "ScaleTranslateMap" || type == "UniformScaleTranslateMap")
            skip(6 * 24, "the transform scale and translation");
        else if (type == "TranslationMap") skip(24, "the transform translation");
        else if (type == "NonlinearFrustumMap" && depth == 0) {
            skip(48 + 16, "the frustum box, taper and depth");
            transform(depth + 1);
        } else
            fail("unknown transform map type '" + type + "'");
    }

    /// Tree::readTopology and readBuffers (RootNode, InternalNode 5 and 4, LeafNode 3).
    void tree() {
        value<std::int32_t>("the buffer count");
        skip(value_size_, "the background value");
        const auto tiles = value<std::uint32_t>("the root tile count");
        const auto children = value<std::uint32_t>("the root child count");
        if (tiles == 0 && children == 0) return;
        check_count(tiles, 12 + value_size_ + 1, "the root claims tiles");
        // Each tile: origin, value, and an active flag read as a C++ bool (only 0 or 1 are
        // defined: UBSan on a fuzzed file).
        for (std::uint32_t i = 0; i < tiles; ++i) {
            skip(12 + value_size_, "a root tile");
            if (value<std::uint8_t>("the active flag of a root tile") > 1)
                fail("a root tile's active flag is neither 0 nor 1");
        }
        check_count(children, 12 + 2 * 4096, "the root claims children");
        // RootNode keeps one child per origin and leaks the one a second child at that origin
        // replaces (LeakSanitizer on a fuzzed file): a file OpenVDB writes never has two.
        std::map<std::array<std::int32_t, 3>, std::uint64_t> leaves_below;
        for (std::uint32_t i = 0; i < children; ++i) {
            std::array<std::int32_t, 3> origin;
            for (auto& c : origin) c = value<std::int32_t>("the origin of a root child");
            if (leaves_below.count(origin))
                fail("two root children at (" + std::to_string(origin[0]) + ", " + std::to_string(origin[1]) + ", " +
                     std::to_string(origin[2]) + ")");
            leaves_below[origin] = internal(5);
        }
        std::uint64_t leaves = 0;
        for (const auto& [origin, n] : leaves_below) leaves += n;
        check_count(leaves, LEAF_MASK + (version_ >= 222 ? 1 : 13), "the topology claims leaf buffers");
        for (std::uint64_t i = 0; i < leaves; ++i) leaf_buffers();
    }

private:
    /// InternalNode::readTopology; returns the number of leaves below.
    std::uint64_t internal(int log2dim) {
        const std::uint64_t size = std::uint64_t(1) << (3 * log2dim), mask_bytes = size / 8;
        need(2 * mask_bytes, "the masks of an internal node");
        const std::uint64_t children = count_on(here(), mask_bytes);
        const std::uint64_t active = count_on(here() + mask_bytes, mask_bytes);
        pos_ += 2 * mask_bytes;
        values(version_ < 222 ? size - children : size, active, mask_bytes, "an internal node");
        if (log2dim == 4) {
            check_count(children, LEAF_MASK, "an internal node claims leaves");
            pos_ += children * LEAF_MASK;  // LeafNode::readTopology: the value mask
            return children;
        }
        check_count(children, 2 * 512, "an internal node claims children");
        std::uint64_t leaves = 0;
        for (std::uint64_t i = 0; i < children; ++i) leaves += internal(4);
        return leaves;
    }

    /// LeafNode::readBuffers (not seekable: io::Stream reads the value mask again).
    void leaf_buffers() {
        need(LEAF_MASK, "the value mask of a leaf");
        const std::uint64_t active = count_on(here(), LEAF_MASK);
        pos_ += LEAF_MASK;
        std::int8_t buffers = 1;
        if (version_ < 222) {
            skip(12, "the origin of a leaf");
            buffers = value<std::int8_t>("the buffer count of a leaf");
        }
        values(512, active, LEAF_MASK, "a leaf");
        // Auxiliary buffers of old files: all values, zipped or not.
        const std::uint32_t zipped = compression_ & openvdb::io::COMPRESS_ZIP;
        for (int i = 1; i < buffers; ++i) data(512, half_ ? 2 : value_size_, zipped, "a leaf");
    }

    /// io::readCompressedValues: the metadata byte, inactive values, selection mask, values.
    void values(std::uint64_t count, std::uint64_t active, std::uint64_t mask_bytes, const char* node) {
        std::int8_t meta = NO_MASK_AND_ALL_VALS;
        if (version_ >= 222) meta = value<std::int8_t>("the compression metadata of a node");
        if (meta == NO_MASK_AND_ONE_INACTIVE_VAL || meta == MASK_AND_ONE_INACTIVE_VAL ||
            meta == MASK_AND_TWO_INACTIVE_VALS) {
            skip(value_size_, "the inactive value of a node");
            if (meta == MASK_AND_TWO_INACTIVE_VALS) skip(value_size_, "the inactive values of a node");
        }
        if (meta == MASK_AND_NO_INACTIVE_VALS || meta == MASK_AND_ONE_INACTIVE_VAL ||
            meta == MASK_AND_TWO_INACTIVE_VALS)
            skip(mask_bytes, "the selection mask of a node");
        if ((compression_ & openvdb::io::COMPRESS_ACTIVE_MASK) && meta != NO_MASK_AND_ALL_VALS &&
            version_ >= 222)
            count = active;
        if (half_) {
            if (count > 0) data(count, 2, compression_, node);  // HalfReader skips empty buffers
        } else
            data(count, value_size_, compression_, node);
    }

    /// io::readData: a blosc or zip chunk (int64 size, negative for raw bytes) or raw values.
    void data(std::uint64_t count, std::uint64_t value_bytes, std::uint32_t compression, const char* node) {
        const std::uint64_t bytes = count * value_bytes;
        const bool blosc = compression & openvdb::io::COMPRESS_BLOSC;
        if (!blosc && !(compression & openvdb::io::COMPRESS_ZIP)) {
            skip(bytes, "the values of a node");
            return;
        }
        const char* kind = blosc ? "blosc" : "zip";
        const auto size = value<std::int64_t>("the size of a compressed chunk");
        if (size <= 0) {
            if (size == std::numeric_limits<std::int64_t>::min() || std::uint64_t(-size) != bytes)
                fail(std::string("the uncompressed ") + kind + " chunk of " + node + " holds " +
                     (size == std::numeric_limits<std::int64_t>::min() ? std::string("2^63")
                                                                        : std::to_string(-size)) +
                     " bytes instead of " + std::to_string(bytes));
            skip(bytes, "an uncompressed chunk");
            return;
        }
        if (std::uint64_t(size) > left())
            fail(std::string("the ") + kind + " chunk of " + node + " claims " + std::to_string(size) +
                 " bytes but " + std::to_string(left()) + " are left in the grid");
        if (blosc) {
            if (std::uint64_t(size) < BLOSC_HEADER)
                fail(std::string("the blosc chunk of ") + node + " has " + std::to_string(size) +
                     " bytes, fewer than its 16-byte header");
            const std::uint32_t nbytes = le32(here() + 4), cbytes = le32(here() + 12);
            if (cbytes != std::uint64_t(size))
                fail(std::string("the blosc header of ") + node + " claims " + std::to_string(cbytes) +
                     " compressed bytes in a chunk of " + std::to_string(size));
            if (nbytes != bytes)
                fail(std::string("the blosc header of ") + node + " claims " + std::to_string(nbytes) +
                     " uncompressed bytes instead of " + std::to_string(bytes));
        }
        pos_ += std::uint64_t(size);
    }

    std::string prefix_;
    const char* data_;
    std::uint64_t size_, base_, pos_ = 0;
    std::uint32_t version_, compression_;
    bool half_;
    std::uint64_t value_size_;
};

}  // namespace

std::uint64_t check_vdb_tree(const std::string& path, const VdbLayout& layout, const VdbGridLayout& g,
                             const char* bytes) {
    std::uint64_t value_size = 0;
    if (g.type == "Tree_float_5_4_3") value_size = 4;
    else if (g.type == "Tree_double_5_4_3") value_size = 8;
    else
        throw Error(path + ": grid " + shown(g.unique_name) + ": cannot check a tree of type " + g.type);
    TreeWalk walk(path, layout, g, bytes, value_size);
    walk.transform();
    if (g.instance_parent.empty()) walk.tree();
    return walk.pos();
}

}  // namespace uos
