// The checked .vdb layout (core/vdb_layout.h) beyond what test_volume_grid.cpp covers through
// read_vdb_grid: the fields read_vdb_layout reports (names with and without the duplicate
// suffix, half floats, per-grid compression, byte ranges that tile the file, delayed-load
// metadata), fixed-size metadata of another size, negative counts and offsets out of order,
// and check_vdb_tree on other tree types, frustum and unknown transforms, and root and
// internal-node counts or duplicate root children that the bytes cannot hold.
#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/vdb_layout.h"
#include "vdb_test_files.h"
#include "uos/core/error.h"
#include "uos/core/volume_grid.h"

namespace uos {
namespace {

namespace fs = std::filesystem;
namespace vdb = openvdb;

using test::patch;
using test::read_bytes;
using test::write_bytes;
using test::write_vdb;

/// A float grid named @p name with one active voxel at each of @p voxels.
vdb::FloatGrid::Ptr voxels(const std::string& name, const std::vector<vdb::Coord>& at) {
    auto g = vdb::FloatGrid::create(0.0f);
    g->setName(name);
    for (const auto& c : at) g->tree().setValue(c, 1.0f);
    return g;
}

/// The message of the Error read_vdb_layout throws on @p bytes ("" when none).
std::string layout_refusal(const std::string& bytes) {
    const std::string path = write_bytes("patched.vdb", bytes);
    try {
        read_vdb_layout(path);
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.rfind(path + ": ", 0), 0u) << m;  // starts with the path
        return m;
    }
    return "";
}

/// The message of the Error check_vdb_tree throws on grid @p index of @p bytes ("" when none).
std::string tree_refusal(const std::string& path, const std::string& bytes, std::size_t index = 0) {
    const VdbLayout layout = read_vdb_layout(path);
    const VdbGridLayout& g = layout.grids.at(index);
    try {
        check_vdb_tree(path, layout, g, bytes.data() + g.meta_end);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

/// Where the tree of @p g starts: after its transform (a uniform scale map, with or without
/// a translation, as OpenVDB writes for createLinearTransform).
std::uint64_t tree_start(const std::string& bytes, const VdbGridLayout& g) {
    std::uint32_t n = 0;
    std::memcpy(&n, bytes.data() + g.meta_end, 4);
    const std::string type = bytes.substr(g.meta_end + 4, n);
    EXPECT_TRUE(type == "UniformScaleMap" || type == "UniformScaleTranslateMap") << type;
    return g.meta_end + 4 + n + (type == "UniformScaleMap" ? 5 : 6) * 24;
}

TEST(VdbLayout, FieldsOfAFileOpenVdbWrites) {
    auto half = voxels("a", {vdb::Coord(1, 2, 3)});
    half->setSaveFloatAsHalf(true);
    auto again = voxels("a", {vdb::Coord(4, 5, 6), vdb::Coord(7, 8, 9)});
    auto vel = vdb::Vec3SGrid::create(vdb::Vec3s(0, 0, 0));
    vel->setName("vel");
    vel->tree().setValue(vdb::Coord(0, 0, 0), vdb::Vec3s(1, 0, 0));
    auto level_set = vdb::tools::createLevelSetSphere<vdb::FloatGrid>(2.0f, vdb::Vec3f(0, 0, 0), 0.5f, 2.0f);
    level_set->setName("ball");
    vdb::MetaMap meta;
    meta.insertMeta("creator", vdb::StringMetadata("uos tests"));
    const std::uint32_t compression = vdb::io::COMPRESS_ZIP | vdb::io::COMPRESS_ACTIVE_MASK;
    const std::string path = write_vdb("fields.vdb", {half, again, vel, level_set}, meta, compression);
    const VdbLayout l = read_vdb_layout(path);
    EXPECT_EQ(l.file_version, vdb::OPENVDB_FILE_VERSION);
    EXPECT_EQ(l.file_size, fs::file_size(path));
    // Magic (8), file version, library major and minor (4 each), offsets flag (1), UUID (36).
    EXPECT_EQ(l.file_meta_begin, 57u);
    EXPECT_GT(l.header_end, l.file_meta_begin);
    ASSERT_EQ(l.grids.size(), 4u);
    // Repeated names get the suffix "\x1e" N on every copy, counting from 0.
    const std::string names[] = {"a\x1e" "0", "a\x1e" "1", "vel", "ball"};
    const std::string types[] = {"Tree_float_5_4_3", "Tree_float_5_4_3", "Tree_vec3s_5_4_3", "Tree_float_5_4_3"};
    std::uint64_t at = l.header_end + 4;  // after the grid count
    for (std::size_t i = 0; i < 4; ++i) {
        const VdbGridLayout& g = l.grids[i];
        SCOPED_TRACE(i);
        EXPECT_EQ(g.unique_name, names[i]);
        EXPECT_EQ(g.name, i < 2 ? "a" : names[i]);
        EXPECT_EQ(g.type, types[i]);
        EXPECT_EQ(g.half_float, i == 0);
        EXPECT_TRUE(g.instance_parent.empty());
        // OpenVDB does not zip level sets.
        EXPECT_EQ(g.compression, i == 3 ? std::uint32_t(vdb::io::COMPRESS_ACTIVE_MASK) : compression);
        // The descriptors and grids tile the file: descriptor (names, three offsets), then the
        // grid: compression flags (4), metadata, transform and tree.
        EXPECT_EQ(g.begin, at);
        EXPECT_EQ(g.descriptor_end, g.begin + 4 + g.unique_name.size() + 4 + types[i].size() +
                                        (i == 0 ? std::strlen("_HalfFloat") : 0) + 4 + 24);
        EXPECT_EQ(g.grid_pos, g.descriptor_end);
        EXPECT_EQ(g.meta_begin, g.grid_pos + 4);
        EXPECT_LT(g.meta_begin, g.meta_end);
        EXPECT_LT(g.meta_end, g.end);
        at = g.end;
    }
    EXPECT_EQ(at, l.file_size);
    // The float trees walk to their grids' ends.
    const std::string bytes = read_bytes(path);
    for (const std::size_t i : {0u, 1u, 3u})
        EXPECT_EQ(check_vdb_tree(path, l, l.grids[i], bytes.data() + l.grids[i].meta_end), l.grids[i].end) << i;
}

/// The one delayed-load range of the one grid of @p path is exactly its "file_delayed_load"
/// entry of type "__delayedload": name, type, size and value.
void expect_delayed_load_entry(const std::string& path) {
    SCOPED_TRACE(path);
    const std::string bytes = read_bytes(path);
    const VdbLayout l = read_vdb_layout(path);
    ASSERT_EQ(l.grids.size(), 1u);
    const auto& ranges = l.grids[0].delayed_load_meta;
    ASSERT_EQ(ranges.size(), 1u);
    const auto [begin, end] = ranges[0];
    EXPECT_GE(begin, l.grids[0].meta_begin + 4);
    EXPECT_LE(end, l.grids[0].meta_end);
    const std::string name = "file_delayed_load", type = "__delayedload";
    std::uint32_t n = 0;
    std::memcpy(&n, bytes.data() + begin, 4);
    EXPECT_EQ(bytes.substr(begin + 4, n), name);
    std::memcpy(&n, bytes.data() + begin + 4 + name.size(), 4);
    EXPECT_EQ(bytes.substr(begin + 8 + name.size(), n), type);
    std::uint32_t size = 0;
    std::memcpy(&size, bytes.data() + begin + 8 + name.size() + type.size(), 4);
    EXPECT_EQ(end, begin + 12 + name.size() + type.size() + size);
}

TEST(VdbLayout, DelayedLoadMetadataIsLocated) {
    // io::File stores "file_delayed_load" metadata (per-leaf masks and compressed sizes) in
    // each grid; that entry alone is listed, not the grid's other metadata.
    auto g = voxels("v", {vdb::Coord(0, 0, 0), vdb::Coord(100, 0, 0)});
    g->insertMeta("note", vdb::StringMetadata("x"));
    g->insertMeta("frame", vdb::Int32Metadata(3));
    expect_delayed_load_entry(write_vdb("delayed_zip.vdb", {g}, vdb::MetaMap(),
                                        vdb::io::COMPRESS_ZIP | vdb::io::COMPRESS_ACTIVE_MASK));
    expect_delayed_load_entry(write_vdb("delayed_none.vdb", {g}, vdb::MetaMap(), vdb::io::COMPRESS_NONE));
}

TEST(VdbLayout, FixedSizeMetadataOfAnotherSizeIsRefused) {
    vdb::MetaMap meta;
    meta.insertMeta("frame", vdb::Int32Metadata(12));
    meta.insertMeta("offset", vdb::Vec3DMetadata(vdb::Vec3d(1, 2, 3)));
    const std::string full = read_bytes(write_vdb("fixed.vdb", {voxels("v", {vdb::Coord(0, 0, 0)})}, meta));
    ASSERT_EQ(layout_refusal(full), "");
    // The size field of each entry, right after its type name.
    const std::string frame = std::string("frame") + std::string("\x05\0\0\0int32", 9);
    const std::string offset = std::string("offset") + std::string("\x05\0\0\0vec3d", 9);
    const auto frame_at = full.find(frame), offset_at = full.find(offset);
    ASSERT_NE(frame_at, std::string::npos);
    ASSERT_NE(offset_at, std::string::npos);
    std::string bytes = full;
    patch(bytes, frame_at + frame.size(), std::uint32_t(5));
    const std::string m = layout_refusal(bytes);
    EXPECT_NE(m.find("metadata 'frame' of type int32 claims 5 bytes instead of 4"), std::string::npos) << m;
    bytes = full;
    patch(bytes, offset_at + offset.size(), std::uint32_t(23));
    const std::string o = layout_refusal(bytes);
    EXPECT_NE(o.find("metadata 'offset' of type vec3d claims 23 bytes instead of 24"), std::string::npos) << o;
}

TEST(VdbLayout, NegativeCountsAndOffsetsOutOfOrderAreRefused) {
    vdb::MetaMap meta;
    meta.insertMeta("creator", vdb::StringMetadata("uos tests"));
    const std::string path = write_vdb("counts.vdb", {voxels("v", {vdb::Coord(0, 0, 0)})}, meta);
    const std::string full = read_bytes(path);
    const VdbLayout l = read_vdb_layout(path);
    std::string bytes = full;
    patch(bytes, l.file_meta_begin, std::int32_t(-1));
    EXPECT_NE(layout_refusal(bytes).find("the file metadata claims -1 entries"), std::string::npos);
    bytes = full;
    patch(bytes, l.header_end, std::int32_t(-3));
    EXPECT_NE(layout_refusal(bytes).find("the file claims -3 grids"), std::string::npos);
    bytes = full;
    patch(bytes, l.grids[0].meta_begin, std::int32_t(-1));
    EXPECT_NE(layout_refusal(bytes).find("the metadata of grid 'v' claims -1 entries"), std::string::npos);
    // The grid offsets: grid before its descriptor's end, data before the grid, end before data.
    const std::uint64_t offsets = l.grids[0].descriptor_end - 24;
    const auto grid_pos = std::int64_t(l.grids[0].grid_pos), end = std::int64_t(l.grids[0].end);
    const std::vector<std::pair<int, std::int64_t>> cases = {
        {0, 0}, {0, grid_pos - 1}, {1, grid_pos - 1}, {2, grid_pos}, {0, end + 1}};
    for (const auto& [field, value] : cases) {
        SCOPED_TRACE(std::to_string(field) + " = " + std::to_string(value));
        bytes = full;
        patch(bytes, offsets + 8 * field, value);
        const std::string m = layout_refusal(bytes);
        EXPECT_NE(m.find("grid 'v' claims bytes "), std::string::npos) << m;
        EXPECT_NE(m.find("out of order or past the file's " + std::to_string(full.size())), std::string::npos) << m;
    }
}

TEST(VdbLayout, TreeCheckTakesOnlyFloatAndDoubleTrees) {
    auto vel = vdb::Vec3SGrid::create(vdb::Vec3s(0, 0, 0));
    vel->setName("vel");
    vel->tree().setValue(vdb::Coord(0, 0, 0), vdb::Vec3s(1, 0, 0));
    auto count = vdb::Int32Grid::create(0);
    count->setName("count");
    const std::string path = write_vdb("types.vdb", {vel, count});
    const std::string bytes = read_bytes(path);
    EXPECT_EQ(tree_refusal(path, bytes, 0), path + ": grid 'vel': cannot check a tree of type Tree_vec3s_5_4_3");
    EXPECT_EQ(tree_refusal(path, bytes, 1), path + ": grid 'count': cannot check a tree of type Tree_int32_5_4_3");
}

TEST(VdbLayout, TransformsFrustumAndUnknown) {
    // A frustum transform nests an affine map: the walk still ends at the grid's end.
    auto frustum = voxels("frustum", {vdb::Coord(1, 1, 1), vdb::Coord(20, 3, 7)});
    frustum->setTransform(
        vdb::math::Transform::createFrustumTransform(vdb::BBoxd(vdb::Vec3d(0, 0, 0), vdb::Vec3d(31, 31, 31)), 0.5, 2.0));
    auto translated = voxels("moved", {vdb::Coord(0, 0, 0)});
    translated->transform().postTranslate(vdb::Vec3d(1, 2, 3));
    const std::string path = write_vdb("frustum.vdb", {frustum, translated});
    const std::string full = read_bytes(path);
    const VdbLayout l = read_vdb_layout(path);
    ASSERT_EQ(l.grids.size(), 2u);
    for (const auto& g : l.grids) EXPECT_EQ(check_vdb_tree(path, l, g, full.data() + g.meta_end), g.end) << g.name;
    EXPECT_EQ(full.substr(l.grids[0].meta_end + 4, 19), "NonlinearFrustumMap");
    // A map type OpenVDB does not have: named, with where it ends.
    const std::uint64_t type_at = l.grids[1].meta_end + 4;
    ASSERT_EQ(full.substr(type_at, 24), "UniformScaleTranslateMap");
    std::string bytes = full;
    bytes[type_at + 23] = 'X';
    const std::string path2 = write_bytes("unknown_map.vdb", bytes);
    const std::string m = tree_refusal(path2, bytes, 1);
    EXPECT_EQ(m, path2 + ": grid 'moved': unknown transform map type 'UniformScaleTranslateMaX' (at byte " +
                     std::to_string(type_at + 24) + ")");
    // read_vdb_layout reads the transform type only as a string.
    EXPECT_EQ(layout_refusal(bytes), "");
}

TEST(VdbLayout, RootAndInternalCountsMustFitTheGrid) {
    const std::string path = write_vdb("root.vdb", {voxels("v", {vdb::Coord(0, 0, 0), vdb::Coord(1, 0, 0)})},
                                       vdb::MetaMap(), vdb::io::COMPRESS_NONE);
    const std::string full = read_bytes(path);
    const VdbLayout l = read_vdb_layout(path);
    const VdbGridLayout& g = l.grids.at(0);
    const std::uint64_t root = tree_start(full, g);  // buffer count, background, tiles, children
    std::uint32_t tiles = 0, children = 0;
    std::memcpy(&tiles, full.data() + root + 8, 4);
    std::memcpy(&children, full.data() + root + 12, 4);
    ASSERT_EQ(tiles, 0u);
    ASSERT_EQ(children, 1u);
    ASSERT_EQ(tree_refusal(path, full), "");
    const std::string left = std::to_string(g.end - (root + 16));
    std::string bytes = full;
    patch(bytes, root + 8, std::uint32_t(0xffffffffu));
    std::string m = tree_refusal(path, bytes);
    EXPECT_NE(m.find("grid 'v': the root claims tiles: 4294967295 of at least 17 bytes each, but " + left +
                     " bytes are left in the grid"),
              std::string::npos)
        << m;
    bytes = full;
    patch(bytes, root + 12, std::uint32_t(1000));
    m = tree_refusal(path, bytes);
    EXPECT_NE(m.find("the root claims children: 1000 of at least 8204 bytes each, but " + left + " bytes are left"),
              std::string::npos)
        << m;
    // The first internal node (after its origin) says the first 4096 of its 32768 slots are
    // children (its child mask comes first).
    bytes = full;
    std::memset(bytes.data() + root + 16 + 12, 0xff, 4096 / 8);
    m = tree_refusal(path, bytes);
    EXPECT_NE(m.find("an internal node claims children: 4096 of at least 1024 bytes each"), std::string::npos) << m;
}

TEST(VdbLayout, TwoRootChildrenAtOneOriginAreRefused) {
    // Voxels in two root children, at (0, 0, 0) and (4096, 0, 0); the second's origin set to
    // the first's.
    const std::string path = write_vdb("two_children.vdb",
                                       {voxels("v", {vdb::Coord(0, 0, 0), vdb::Coord(4096, 0, 0)})}, vdb::MetaMap(),
                                       vdb::io::COMPRESS_NONE);
    const std::string full = read_bytes(path);
    const VdbLayout l = read_vdb_layout(path);
    const std::uint64_t root = tree_start(full, l.grids.at(0));
    std::uint32_t children = 0;
    std::memcpy(&children, full.data() + root + 12, 4);
    ASSERT_EQ(children, 2u);
    ASSERT_EQ(tree_refusal(path, full), "");
    std::string second(12, '\0');
    patch(second, 0, std::int32_t(4096));
    const auto at = full.find(second, root + 16 + 12);
    ASSERT_NE(at, std::string::npos);
    std::string bytes = full;
    patch(bytes, at, std::int32_t(0));
    const std::string m = tree_refusal(path, bytes);
    EXPECT_NE(m.find("grid 'v': two root children at (0, 0, 0)"), std::string::npos) << m;
}

#ifdef OPENVDB_USE_BLOSC
TEST(VdbLayout, ABloscChunkShorterThanItsHeaderIsRefused) {
    auto g = voxels("v", {});
    for (int i = 0; i < 8; ++i) g->tree().setValue(vdb::Coord(i, 0, 0), float(i + 1));
    const std::string path = write_vdb("blosc.vdb", {g}, vdb::MetaMap(), vdb::io::COMPRESS_BLOSC);
    const std::string full = read_bytes(path);
    const VdbLayout l = read_vdb_layout(path);
    ASSERT_EQ(tree_refusal(path, full), "");
    // The one leaf's buffer is the last thing in the grid: value mask (64), metadata byte,
    // whatever that says follows, then the chunk (int64 size, blosc header, data).
    const std::uint64_t end = l.grids[0].end;
    std::uint64_t chunk = 0;
    for (std::uint64_t at = tree_start(full, l.grids[0]); at + 8 < end; ++at) {
        std::int64_t size = 0;
        std::memcpy(&size, full.data() + at, 8);
        if (size >= 16 && std::uint64_t(size) == end - at - 8) {
            std::uint32_t cbytes = 0;
            std::memcpy(&cbytes, full.data() + at + 8 + 12, 4);
            if (cbytes == std::uint32_t(size)) chunk = at;
        }
    }
    ASSERT_GT(chunk, 0u) << "no blosc chunk at the grid's end";
    std::string bytes = full;
    patch(bytes, chunk, std::int64_t(8));
    const std::string m = tree_refusal(path, bytes);
    EXPECT_NE(m.find("grid 'v': the blosc chunk of a leaf has 8 bytes, fewer than its 16-byte header"),
              std::string::npos)
        << m;
}
#endif

}  // namespace
}  // namespace uos
