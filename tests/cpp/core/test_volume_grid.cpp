// The .vdb reader: list_vdb_grids and read_vdb_grid against io::File on files OpenVDB
// writes, and damaged files (fuzz input, truncations, huge length fields) that must throw
// uos::Error instead of crashing or allocating what the file claims.
#include <gtest/gtest.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "core/vdb_layout.h"
#include "vdb_test_files.h"
#include "uos/core/error.h"
#include "uos/io/mesh_io.h"
#include "uos/core/mesh_to_level_set.h"
#include "uos/core/volume_grid.h"

namespace {

namespace fs = std::filesystem;
using namespace openvdb;

using uos::test::patch;
using uos::test::read_bytes;
using uos::test::write_bytes;
using uos::test::write_vdb;

/// list_vdb_grids and read_vdb_grid agree with io::File reading the file directly.
void expect_same_as_io_file(const std::string& path, const std::vector<std::string>& extra_names = {}) {
    SCOPED_TRACE(path);
    io::File file(path);
    file.open(false);
    std::vector<std::pair<std::string, std::string>> expected;
    const GridPtrVecPtr metadata = file.readAllGridMetadata();
    for (const auto& g : *metadata) expected.emplace_back(g->getName(), g->valueType());
    EXPECT_EQ(uos::list_vdb_grids(path), expected);
    std::vector<std::string> names = extra_names;
    // read_vdb_grid takes "" for the first scalar grid; an unnamed one is "[0]".
    for (const auto& [name, type] : expected)
        if (!name.empty() && (type == "float" || type == "double")) names.push_back(name);
    for (const std::string& name : names) {
        SCOPED_TRACE(name);
        const FloatGrid::Ptr ours = uos::read_vdb_grid(path, name);
        const GridBase::Ptr theirs = file.readGrid(name);
        ASSERT_TRUE(ours);
        EXPECT_EQ(ours->getName(), theirs->getName());
        EXPECT_EQ(ours->getGridClass(), theirs->getGridClass());
        EXPECT_EQ(ours->activeVoxelCount(), theirs->activeVoxelCount());
        EXPECT_EQ(ours->transform(), theirs->transform());
        auto check = [&](const auto& grid) {
            const auto acc = ours->getConstAccessor();
            std::size_t n = 0;
            for (auto it = grid.cbeginValueOn(); it; ++it, ++n)
                if (float(*it) != acc.getValue(it.getCoord())) {
                    ADD_FAILURE() << "value at " << it.getCoord() << ": " << acc.getValue(it.getCoord())
                                  << " instead of " << *it;
                    break;
                }
            EXPECT_EQ(float(grid.background()), ours->background());
            return n;
        };
        if (auto fg = gridPtrCast<FloatGrid>(theirs)) check(*fg);
        else if (auto dg = gridPtrCast<DoubleGrid>(theirs)) check(*dg);
        else ADD_FAILURE() << "io::File read a " << theirs->valueType() << " grid";
    }
    file.close();
}

FloatGrid::Ptr small_sphere(float radius = 3.0f) {
    auto g = tools::createLevelSetSphere<FloatGrid>(radius, Vec3f(2, 1, 0), 0.5f, 2.0f);
    g->setName("surface");
    return g;
}

DoubleGrid::Ptr double_fog() {
    auto g = DoubleGrid::create(0.0);
    g->setName("density");
    g->setGridClass(GRID_FOG_VOLUME);
    g->setTransform(math::Transform::createLinearTransform(0.25));
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 5; ++j)
            for (int k = 0; k < 4; ++k) g->tree().setValue(Coord(i - 2, j, k + 30), 0.1 * (i + j + k));
    return g;
}

std::string expect_uos_error(const std::string& path) {
    std::string message;
    try {
        uos::read_vdb_grid(path, "");
        ADD_FAILURE() << path << ": read_vdb_grid did not throw";
    } catch (const uos::Error& e) {
        message = e.what();
    }
    EXPECT_THROW(uos::list_vdb_grids(path), uos::Error);
    EXPECT_NE(message.find(path), std::string::npos) << message;
    return message;
}

}  // namespace

TEST(DenseGrid, BadOriginOrBackgroundIsAnError) {
    using uos::Error;
    using uos::grid_from_dense;
    std::vector<float> values(27, 1.0f);
    values[13] = -1.0f;
    const double origin[3] = {1, 2, 3};
    const auto grid = grid_from_dense(values.data(), 3, 3, 3, 0.5, origin, 0.0f);
    EXPECT_EQ(grid->activeVoxelCount(), 27u);
    EXPECT_EQ(grid->tree().getValue(openvdb::Coord(1, 1, 1)), -1.0f);
    const auto message = [&](const double* o, float background) {
        try {
            grid_from_dense(values.data(), 3, 3, 3, 0.5, o, background);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    const double nan_origin[3] = {1, std::nan(""), 3}, inf_origin[3] = {std::numeric_limits<double>::infinity(), 0, 0};
    EXPECT_EQ(message(nan_origin, 0.0f), "dense grid: the origin must be finite");
    EXPECT_EQ(message(inf_origin, 0.0f), "dense grid: the origin must be finite");
    EXPECT_EQ(message(origin, std::numeric_limits<float>::quiet_NaN()), "dense grid: the background value must be finite");
    EXPECT_EQ(message(origin, std::numeric_limits<float>::infinity()), "dense grid: the background value must be finite");
}

TEST(VdbRead, LevelSetAndDoubleFogMatchIoFile) {
    uos::init_openvdb();
    expect_same_as_io_file(write_vdb("level_set.vdb", {small_sphere(5.0f)}));
    expect_same_as_io_file(write_vdb("level_set_zip.vdb", {small_sphere(5.0f)}, MetaMap(),
                                     io::COMPRESS_ZIP | io::COMPRESS_ACTIVE_MASK));
    expect_same_as_io_file(write_vdb("double_fog.vdb", {double_fog()}, MetaMap(), io::COMPRESS_ZIP));
    expect_same_as_io_file(write_vdb("uncompressed.vdb", {double_fog(), small_sphere()}, MetaMap(),
                                     io::COMPRESS_NONE));
#ifdef OPENVDB_USE_BLOSC
    expect_same_as_io_file(write_vdb("level_set_blosc.vdb", {small_sphere()}, MetaMap(),
                                     io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK));
#endif
    auto half = small_sphere();
    half->setSaveFloatAsHalf(true);
    expect_same_as_io_file(write_vdb("half.vdb", {half}));
    EXPECT_EQ(uos::read_vdb_grid((uos::test::vdb_temp_dir() / "double_fog.vdb").string(), "")->getGridClass(),
              GRID_FOG_VOLUME);
}

TEST(VdbRead, GridsWithTheSameNameAndOtherTypes) {
    uos::init_openvdb();
    auto a = FloatGrid::create(0.0f);
    a->setName("a");
    a->tree().setValue(Coord(1, 2, 3), 1.0f);
    auto b = FloatGrid::create(0.0f);
    b->setName("a");
    b->tree().setValue(Coord(4, 5, 6), 2.0f);
    b->tree().setValue(Coord(7, 8, 9), 2.0f);
    auto vel = Vec3SGrid::create(Vec3s(0, 0, 0));
    vel->setName("velocity");
    vel->tree().setValue(Coord(0, 0, 0), Vec3s(1, 0, 0));
    auto unnamed = FloatGrid::create(0.0f);
    unnamed->tree().setValue(Coord(0, 0, 0), 3.0f);
    const std::string path = write_vdb("same_name.vdb", {vel, b->deepCopy(), a, b, unnamed});
    expect_same_as_io_file(path, {"a[1]", "a[2]", "[0]"});
    const auto listed = uos::list_vdb_grids(path);
    ASSERT_EQ(listed.size(), 5u);
    EXPECT_EQ(listed[0], std::make_pair(std::string(), std::string("float")));
    EXPECT_EQ(listed[1], std::make_pair(std::string("a"), std::string("float")));
    EXPECT_EQ(listed[4], std::make_pair(std::string("velocity"), std::string("vec3s")));
    EXPECT_EQ(uos::read_vdb_grid(path, "a")->activeVoxelCount(), 2);
    EXPECT_EQ(uos::read_vdb_grid(path, "a[1]")->activeVoxelCount(), 1);
    try {
        uos::read_vdb_grid(path, "velocity");
        ADD_FAILURE() << "a vector grid was read";
    } catch (const uos::Error& e) {
        EXPECT_NE(std::string(e.what()).find("holds vec3s values"), std::string::npos) << e.what();
    }
    try {
        uos::read_vdb_grid(path, "nope");
        ADD_FAILURE() << "a missing grid was read";
    } catch (const uos::Error& e) {
        EXPECT_NE(std::string(e.what()).find("no grid named 'nope'; grids: "), std::string::npos) << e.what();
    }
}

TEST(VdbRead, InstanceGridAndFileMetadata) {
    uos::init_openvdb();
    auto parent = small_sphere();
    auto instance = parent->copyGrid();  // shares the tree: io::File writes an instance
    instance->setName("instance");
    instance->setTransform(math::Transform::createLinearTransform(2.0));
    MetaMap meta;
    meta.insertMeta("creator", StringMetadata("uos tests"));
    meta.insertMeta("frame", Int32Metadata(12));
    meta.insertMeta("offset", Vec3DMetadata(Vec3d(1, 2, 3)));
    parent->insertMeta("note", StringMetadata("a grid note"));
    const std::string path = write_vdb("instance.vdb", {parent, instance}, meta);
    const uos::VdbLayout layout = uos::read_vdb_layout(path);
    ASSERT_EQ(layout.grids.size(), 2u);
    EXPECT_EQ(layout.grids[1].instance_parent, "surface");
    expect_same_as_io_file(path);
    const auto ours = uos::read_vdb_grid(path, "instance");
    EXPECT_EQ(ours->activeVoxelCount(), parent->activeVoxelCount());
    EXPECT_DOUBLE_EQ(ours->voxelSize()[0], 2.0);

    auto empty = FloatGrid::create(1.0f);
    empty->setName("empty");
    expect_same_as_io_file(write_vdb("empty.vdb", {empty}, meta, io::COMPRESS_NONE));
    expect_same_as_io_file(write_vdb("meta_only.vdb", {small_sphere()}, meta));
}

TEST(VdbRead, FuzzedFileThrowsWithoutAllocating) {
    uos::init_openvdb();
    // A 368-byte fuzz finding: OpenVDB alone allocated ~3 GB reading it.
    static const unsigned char bytes[] = {
  0x20, 0x42, 0x44, 0x56, 0x00, 0x00, 0x00, 0x00, 0xe0, 0x00, 0x00, 0x00,
  0x0a, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x37, 0x62, 0x64,
  0x66, 0x63, 0x34, 0x34, 0x36, 0x2d, 0x63, 0x65, 0x36, 0x39, 0x2d, 0x34,
  0x31, 0x34, 0x66, 0x2d, 0x38, 0x35, 0x62, 0x32, 0x2d, 0x65, 0x61, 0x33,
  0x61, 0x30, 0x39, 0x65, 0x34, 0x61, 0x32, 0x35, 0x33, 0x00, 0x00, 0x00,
  0x00, 0x01, 0x00, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00, 0x65, 0x6d, 0x70,
  0x74, 0x79, 0x10, 0x00, 0x00, 0x00, 0x54, 0x72, 0x65, 0x65, 0x5f, 0x66,
  0x6c, 0x6f, 0x61, 0x74, 0x5f, 0x35, 0x5f, 0x34, 0x5f, 0x33, 0x00, 0x00,
  0x00, 0x00, 0x7a, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x53, 0x02,
  0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x53, 0x02, 0x00, 0x00, 0x00, 0x00,
  0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x08, 0x00, 0x00, 0x00, 0x0d, 0x00,
  0x00, 0x00, 0x66, 0x69, 0x6c, 0x65, 0x5f, 0x62, 0x62, 0x6f, 0x78, 0x5f,
  0x6d, 0x61, 0x78, 0x05, 0x00, 0x00, 0x00, 0x76, 0x65, 0x63, 0x33, 0x69,
  0x0c, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x00, 0x00, 0x00, 0x80,
  0x00, 0x00, 0x00, 0x80, 0x0d, 0x00, 0x00, 0x00, 0x66, 0x69, 0x6c, 0x65,
  0x5f, 0x62, 0x62, 0x6f, 0x78, 0x5f, 0x6d, 0x69, 0x6e, 0x05, 0x00, 0x00,
  0x00, 0x76, 0x65, 0x63, 0x33, 0x69, 0x0c, 0x00, 0x00, 0x00, 0xff, 0xff,
  0xff, 0x7f, 0xff, 0xff, 0xff, 0x7f, 0xff, 0xff, 0xff, 0x7f, 0x10, 0x00,
  0x00, 0x00, 0x66, 0x69, 0x6c, 0x65, 0x5f, 0x63, 0x6f, 0x6d, 0x70, 0x72,
  0x65, 0x73, 0x73, 0x69, 0x6f, 0x6e, 0x06, 0x00, 0x00, 0x00, 0x73, 0x74,
  0x72, 0x69, 0x6e, 0x67, 0x04, 0x00, 0x00, 0x00, 0x6e, 0x6f, 0x6e, 0x65,
  0x11, 0x00, 0x00, 0x00, 0x66, 0x69, 0x6c, 0x20, 0x42, 0x44, 0x56, 0x00,
  0x00, 0x00, 0x00, 0xe0, 0x00, 0x00, 0x00, 0x0a, 0x00, 0x00, 0x00, 0x00,
  0x00, 0x00, 0x00, 0x01, 0x37, 0x62, 0x64, 0x66, 0x63, 0x34, 0x34, 0x36,
  0x2d, 0x63, 0x65, 0x36, 0x39, 0x2d, 0x34, 0x31, 0x34, 0x66, 0x2d, 0x38,
  0x35, 0x62, 0x32, 0x2d, 0x65, 0x61, 0x33, 0x61, 0x30, 0x39, 0x65, 0x34,
  0x61, 0x32, 0x35, 0x33, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00,
  0x05, 0x00, 0x00, 0x00, 0x65, 0x6d, 0x65, 0x5f, 0x64, 0x65, 0x6c, 0x61,
  0x79, 0x65, 0x64, 0x5f, 0x6c, 0x6f, 0x61, 0x64, 0x0d, 0x00, 0x00, 0x00,
  0x5f, 0x5f, 0x64, 0x65, 0x6c, 0x61, 0x70, 0x74, 0x79, 0x10, 0x00, 0x00,
  0x00, 0x54, 0x72, 0x65, 0x65, 0x79, 0x65, 0x5f};
    const std::string path =
        write_bytes("fuzzed.vdb", std::string(reinterpret_cast<const char*>(bytes), sizeof bytes));
    const auto start = std::chrono::steady_clock::now();
    const std::string message = expect_uos_error(path);
    EXPECT_NE(message.find("grid 'empty' claims bytes"), std::string::npos) << message;
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST(VdbRead, TruncatedFilesThrowOrReadTheWholeGrid) {
    uos::init_openvdb();
    for (std::uint32_t compression : {std::uint32_t(io::COMPRESS_NONE), std::uint32_t(io::COMPRESS_ZIP),
                                      std::uint32_t(io::COMPRESS_ACTIVE_MASK)}) {
        auto grid = small_sphere(2.0f);
        grid->insertMeta("note", StringMetadata("truncate me"));
        if (compression & io::COMPRESS_ZIP) grid->setGridClass(GRID_UNKNOWN);  // else zip is off
        const std::string path =
            write_vdb("truncate_" + std::to_string(compression) + ".vdb", {grid}, MetaMap(), compression);
        const std::string full = read_bytes(path);
        const uos::VdbLayout layout = uos::read_vdb_layout(path);
        ASSERT_EQ(layout.grids.size(), 1u);
        const auto& g = layout.grids[0];
        const auto voxels = grid->activeVoxelCount();
        // Every 7th byte (uncompressed files are ~200 KB: about 150 cuts there).
        const std::size_t step = std::max<std::size_t>(7, full.size() / 150);
        int ends_early = 0;  // cuts that OpenVDB itself ran into
        // Cut files: every prefix fails in the layout check.
        for (std::size_t n = 0; n < full.size(); n += step) {
            SCOPED_TRACE(n);
            expect_uos_error(write_bytes("cut.vdb", full.substr(0, n)));
        }
        // Cut grids: the offsets say the grid ends early, so OpenVDB itself runs out of data.
        for (std::uint64_t end = g.grid_pos; end < g.end; end += step) {
            SCOPED_TRACE(end);
            std::string bytes = full.substr(0, end);
            const std::uint64_t offsets = g.descriptor_end - 24;
            std::int64_t block = 0;
            std::memcpy(&block, bytes.data() + offsets + 8, 8);
            patch(bytes, offsets + 8, std::min<std::int64_t>(block, std::int64_t(end)));
            patch(bytes, offsets + 16, std::int64_t(end));
            const std::string cut = write_bytes("cut_grid.vdb", bytes);
            try {
                EXPECT_EQ(uos::read_vdb_grid(cut, "")->activeVoxelCount(), voxels);
            } catch (const uos::Error& e) {
                EXPECT_NE(std::string(e.what()).find(cut), std::string::npos) << e.what();
                ends_early += std::string(e.what()).find("ends early") != std::string::npos;
            }
        }
        EXPECT_GT(ends_early, 0);
    }
}

TEST(VdbRead, HugeLengthFieldsNameTheProblem) {
    uos::init_openvdb();
    MetaMap meta;
    meta.insertMeta("creator", StringMetadata("uos tests"));
    const std::string path = write_vdb("huge.vdb", {small_sphere()}, meta);
    const std::string full = read_bytes(path);
    const uos::VdbLayout layout = uos::read_vdb_layout(path);
    const std::uint64_t meta_at = layout.file_meta_begin;
    const std::int32_t huge = 0x7fffffff;
    struct Case {
        std::uint64_t at;
        const char* expected;
    };
    // File metadata: count, then "creator" (4 + 7 bytes), "string" (4 + 6 bytes), size.
    const Case cases[] = {
        {meta_at, "the file metadata claims 2147483647 entries"},
        {meta_at + 4, "claims 2147483647 bytes"},
        {meta_at + 4 + 11 + 10, "metadata 'creator' claims 2147483647 bytes but"},
        {layout.header_end, "the file claims 2147483647 grids"},
        {layout.header_end + 4, "the name of grid 0 claims 2147483647 bytes"},
        {layout.grids[0].meta_begin, "the metadata of grid 'surface' claims 2147483647 entries"},
        {layout.grids[0].descriptor_end - 8, "grid 'surface' claims bytes"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.expected);
        std::string bytes = full;
        patch(bytes, c.at, huge);
        const std::string message = expect_uos_error(write_bytes("patched.vdb", bytes));
        EXPECT_NE(message.find(c.expected), std::string::npos) << message;
    }
    // Not a VDB file, an old version, a streamed file.
    std::string bytes = full;
    bytes[0] = 'x';
    EXPECT_NE(expect_uos_error(write_bytes("patched.vdb", bytes)).find("no VDB magic number"), std::string::npos);
    bytes = full;
    patch(bytes, 8, std::uint32_t(210));
    EXPECT_NE(expect_uos_error(write_bytes("patched.vdb", bytes)).find("version 210 is older than 221"),
              std::string::npos);
    bytes = full;
    bytes[20] = 0;
    EXPECT_NE(expect_uos_error(write_bytes("patched.vdb", bytes)).find("without grid offsets"), std::string::npos);
    EXPECT_NE(expect_uos_error((uos::test::vdb_temp_dir() / "missing.vdb").string()).find("no such file"), std::string::npos);
}

namespace {

/// The walk of each float or double grid's transform and tree ends exactly at the grid's end.
void expect_walk_ends_at_grid_ends(const std::string& path) {
    SCOPED_TRACE(path);
    const std::string full = read_bytes(path);
    const uos::VdbLayout layout = uos::read_vdb_layout(path);
    for (const auto& g : layout.grids) {
        if (g.type != "Tree_float_5_4_3" && g.type != "Tree_double_5_4_3") continue;
        SCOPED_TRACE(g.unique_name);
        EXPECT_EQ(uos::check_vdb_tree(path, layout, g, full.data() + g.meta_end), g.end);
    }
}

/// Every compression io::File writes (zip only for grids that are not level sets or fog),
/// with and without half floats: the walk ends at each grid's end, and read_vdb_grid
/// reads every active value as io::File does.
void expect_all_compressions_round_trip(const std::string& name, FloatGrid::Ptr grid) {
    const std::uint32_t compressions[] = {
        io::COMPRESS_NONE, io::COMPRESS_ACTIVE_MASK, io::COMPRESS_ZIP,
        io::COMPRESS_ZIP | io::COMPRESS_ACTIVE_MASK,
#ifdef OPENVDB_USE_BLOSC
        io::COMPRESS_BLOSC, io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK,
#endif
    };
    for (const bool half : {false, true})
        for (const std::uint32_t c : compressions) {
            auto g = grid->deepCopy();
            g->setSaveFloatAsHalf(half);
            if (c & io::COMPRESS_ZIP) g->setGridClass(GRID_UNKNOWN);  // else zip is off
            const std::string path = write_vdb(name + "_" + std::to_string(c) + (half ? "_half" : "") + ".vdb",
                                               {g}, MetaMap(), c);
            expect_walk_ends_at_grid_ends(path);
            expect_same_as_io_file(path);
        }
}

/// read_vdb_grid throws uos::Error naming the file (list_vdb_grids reads no tree).
std::string expect_read_error(const std::string& path) {
    try {
        uos::read_vdb_grid(path, "");
        ADD_FAILURE() << path << ": read_vdb_grid did not throw";
    } catch (const uos::Error& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        return e.what();
    }
    return {};
}

/// Where the first compressed leaf chunk (its int64 size) lies: the leaf buffers follow one
/// another from the grid's data offset, each its value mask, its metadata byte, what that
/// byte says follows, then a chunk (a negative size for raw bytes).
std::uint64_t first_compressed_leaf_chunk(const std::string& bytes, const uos::VdbGridLayout& g,
                                          std::uint64_t value_size) {
    std::int64_t block = 0;
    std::memcpy(&block, bytes.data() + g.descriptor_end - 16, 8);
    for (std::uint64_t at = std::uint64_t(block); at + 64 < g.end;) {
        at += 64;
        const int meta = bytes[at++];
        if (meta == 2 || meta == 4) at += value_size;
        if (meta == 5) at += 2 * value_size;
        if (meta >= 3 && meta <= 5) at += 64;
        std::int64_t size = 0;
        std::memcpy(&size, bytes.data() + at, 8);
        if (size > 0) return at;
        at += 8 + std::uint64_t(-size);
    }
    ADD_FAILURE() << "no compressed leaf chunk";
    return 0;
}

}  // namespace

TEST(VdbRead, TreeWalkEndsAtEachGridEnd) {
    uos::init_openvdb();
    for (const char* name : {"level_set.vdb", "level_set_zip.vdb", "double_fog.vdb", "uncompressed.vdb",
                             "half.vdb", "same_name.vdb", "instance.vdb", "empty.vdb", "meta_only.vdb"}) {
        const auto path = uos::test::vdb_temp_dir() / name;
        if (fs::exists(path)) expect_walk_ends_at_grid_ends(path.string());
    }
    auto half_double = double_fog();
    half_double->setSaveFloatAsHalf(true);
    for (const std::uint32_t c : {std::uint32_t(io::COMPRESS_NONE), std::uint32_t(io::COMPRESS_ZIP),
                                  std::uint32_t(io::COMPRESS_ACTIVE_MASK)}) {
        half_double->setGridClass(GRID_UNKNOWN);
        const std::string path = write_vdb("half_double_" + std::to_string(c) + ".vdb", {half_double}, MetaMap(), c);
        expect_walk_ends_at_grid_ends(path);
        expect_same_as_io_file(path);
    }
    // Leaves whose inactive values are the background (metadata 0), another value (2), the
    // background and another (4), two others (5), the background and its negative (3) or
    // three values (6): io::readCompressedValues reads other inactive values in full
    // precision, then a selection mask for 3, 4 and 5.
    auto odd = FloatGrid::create(1.0f);
    odd->setName("odd");
    odd->setGridClass(GRID_UNKNOWN);
    auto leaf = [&](int z, float inactive, std::vector<std::pair<int, float>> others) {
        odd->tree().fill(CoordBBox(Coord(0, 0, z), Coord(7, 7, z + 7)), inactive, false);
        odd->tree().setValueOn(Coord(1, 1, z + 1), 2.0f);
        for (const auto& [y, v] : others) odd->tree().setValueOff(Coord(0, y, z), v);
    };
    leaf(0, 1.0f, {});                       // 0
    leaf(16, 5.0f, {});                      // 2
    leaf(32, 1.0f, {{3, 7.0f}});             // 4
    leaf(48, 7.0f, {{3, 9.0f}});             // 5
    leaf(64, -1.0f, {{3, 1.0f}});            // 3
    leaf(80, 1.0f, {{3, 7.0f}, {4, 9.0f}});  // 6
    odd->tree().addTile(2, Coord(4096, 0, 0), 3.0f, true);  // an internal node's tile values
    for (const bool half : {false, true})
        for (const std::uint32_t c : {std::uint32_t(io::COMPRESS_ACTIVE_MASK),
                                      std::uint32_t(io::COMPRESS_ZIP | io::COMPRESS_ACTIVE_MASK),
                                      std::uint32_t(io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK)}) {
            odd->setSaveFloatAsHalf(half);
            const std::string path =
                write_vdb("odd_" + std::to_string(c) + (half ? "_half" : "") + ".vdb", {odd}, MetaMap(), c);
            expect_walk_ends_at_grid_ends(path);
            expect_same_as_io_file(path);
        }

    // File versions 222 and 223 store float trees as 224 does.
    auto grid = small_sphere(4.0f);
    grid->setGridClass(GRID_UNKNOWN);
    for (const std::uint32_t c : {std::uint32_t(io::COMPRESS_ZIP | io::COMPRESS_ACTIVE_MASK),
                                  std::uint32_t(io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK)})
        for (const std::uint32_t version : {222u, 223u}) {
            std::string bytes = read_bytes(write_vdb("version.vdb", {grid}, MetaMap(), c));
            patch(bytes, 8, version);
            const std::string path = write_bytes("version_" + std::to_string(version) + "_" + std::to_string(c) + ".vdb", bytes);
            EXPECT_EQ(uos::read_vdb_layout(path).file_version, version);
            expect_walk_ends_at_grid_ends(path);
            expect_same_as_io_file(path);
        }
}

TEST(VdbRead, LargeGridsRoundTripWithEveryCompression) {
    uos::init_openvdb();
    auto sphere = tools::createLevelSetSphere<FloatGrid>(8.0f, Vec3f(1, 2, 3), 0.1f, 3.0f);
    sphere->setName("sphere");
    expect_all_compressions_round_trip("large_sphere", sphere);

    // CGAL's bunny (37,706 vertices) as a level set, when the CGAL data is installed.
    const fs::path data = "/usr/share/doc/libcgal-dev/data.tar.gz";
    if (!fs::exists(data)) return;
    const std::string command = "tar xzf " + data.string() + " -C " + uos::test::vdb_temp_dir().string() +
                                " data/meshes/bunny00.off 2>/dev/null";
    if (std::system(command.c_str()) != 0) return;
    const uos::TriangleMesh mesh = uos::read_mesh((uos::test::vdb_temp_dir() / "data/meshes/bunny00.off").string());
    uos::Vec3 lo, hi;
    uos::mesh_bounds(mesh, lo, hi);
    const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    auto bunny = uos::mesh_to_level_set(mesh, extent / 200.0);
    bunny->setName("bunny");
    ASSERT_GT(bunny->activeVoxelCount(), 100000);
    expect_all_compressions_round_trip("bunny", bunny);

    // read_vdb_grid on the largest (uncompressed) bunny, against the walk alone.
    const std::string path = (uos::test::vdb_temp_dir() / "bunny_0.vdb").string();
    const std::string full = read_bytes(path);
    const uos::VdbLayout layout = uos::read_vdb_layout(path);
    auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t end = uos::check_vdb_tree(path, layout, layout.grids[0], full.data() + layout.grids[0].meta_end);
    auto t1 = std::chrono::steady_clock::now();
    EXPECT_EQ(end, layout.grids[0].end);
    uos::read_vdb_grid(path, "");
    auto t2 = std::chrono::steady_clock::now();
    std::cout << "bunny: " << full.size() << " bytes, " << bunny->tree().leafCount() << " leaves; walk "
              << std::chrono::duration<double, std::milli>(t1 - t0).count() << " ms, read_vdb_grid "
              << std::chrono::duration<double, std::milli>(t2 - t1).count() << " ms\n";
}

TEST(VdbRead, DamagedChunksThrowQuickly) {
    uos::init_openvdb();
    const std::int64_t huge = std::numeric_limits<std::int64_t>::max();
    for (const std::uint32_t c : {std::uint32_t(io::COMPRESS_ZIP | io::COMPRESS_ACTIVE_MASK),
                                  std::uint32_t(io::COMPRESS_ZIP)
#ifdef OPENVDB_USE_BLOSC
                                  , std::uint32_t(io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK),
                                  std::uint32_t(io::COMPRESS_BLOSC)
#endif
         }) {
        SCOPED_TRACE(c);
        auto grid = small_sphere(5.0f);
        grid->setGridClass(GRID_UNKNOWN);
        const std::string path = write_vdb("chunks_" + std::to_string(c) + ".vdb", {grid}, MetaMap(), c);
        const std::string full = read_bytes(path);
        const uos::VdbLayout layout = uos::read_vdb_layout(path);
        ASSERT_EQ(layout.grids.size(), 1u);
        const auto& g = layout.grids[0];
        const std::uint64_t at = first_compressed_leaf_chunk(full, g, 4);
        std::int64_t size = 0;
        std::memcpy(&size, full.data() + at, 8);
        ASSERT_GT(size, 0);
        const bool blosc = c & io::COMPRESS_BLOSC;
        const std::string kind = blosc ? "the blosc chunk of a leaf claims " : "the zip chunk of a leaf claims ";
        const std::int64_t past_end = std::int64_t(g.end - (at + 8)) + 1;
        std::vector<std::pair<std::int64_t, std::string>> sizes = {
            {huge, kind + std::to_string(huge) + " bytes"},
            {past_end, kind + std::to_string(past_end) + " bytes"},
            {-huge, "chunk of a leaf holds " + std::to_string(huge) + " bytes instead of"},
            {std::numeric_limits<std::int64_t>::min(), "holds 2^63 bytes instead of"},
        };
        for (const auto& [value, expected] : sizes) {
            SCOPED_TRACE(expected);
            std::string bytes = full;
            patch(bytes, at, value);
            const auto start = std::chrono::steady_clock::now();
            const std::string message = expect_read_error(write_bytes("chunk.vdb", bytes));
            EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
            EXPECT_NE(message.find(expected), std::string::npos) << message;
            EXPECT_NE(message.find("grid 'surface'"), std::string::npos) << message;
        }
        if (!blosc) continue;
        std::uint32_t nbytes = 0, cbytes = 0;
        std::memcpy(&nbytes, full.data() + at + 8 + 4, 4);
        std::memcpy(&cbytes, full.data() + at + 8 + 12, 4);
        EXPECT_EQ(cbytes, std::uint32_t(size));
        const std::pair<std::uint64_t, std::uint32_t> header[] = {
            {12, cbytes + 1}, {12, 0xffffffffu}, {12, 3}, {4, nbytes + 4}, {4, 0xffffffffu}};
        for (const auto& [offset, value] : header) {
            SCOPED_TRACE(offset);
            std::string bytes = full;
            patch(bytes, at + 8 + offset, value);
            const auto start = std::chrono::steady_clock::now();
            const std::string message = expect_read_error(write_bytes("chunk.vdb", bytes));
            EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
            const std::string expected = "the blosc header of a leaf claims " + std::to_string(value) +
                                         (offset == 12 ? " compressed bytes in a chunk of " + std::to_string(size)
                                                       : " uncompressed bytes instead of ");
            EXPECT_NE(message.find(expected), std::string::npos) << message;
        }
    }
}

// Fuzzing found (UBSan): OpenVDB reads a root tile's active flag and a bool metadata value as
// C++ bools, so a byte other than 0 or 1 was undefined behaviour; both are refused first.
TEST(VdbRead, BoolBytesOtherThanZeroOrOneAreRefused) {
    FloatGrid::Ptr tile = FloatGrid::create(0.0f);
    tile->setName("tile");
    tile->tree().addTile(3, Coord(8192, 0, 0), 1.5f, true);  // a root-level tile
    tile->insertMeta("flag", BoolMetadata(true));
    std::string bytes = read_bytes(write_vdb("bool_bytes.vdb", {tile}));
    // The tile: origin (8192, 0, 0), value 1.5, active 1.
    std::string tile_bytes(17, '\0');
    patch(tile_bytes, 0, std::int32_t(8192));
    patch(tile_bytes, 12, 1.5f);
    tile_bytes[16] = 1;
    const auto tile_at = bytes.find(tile_bytes);
    ASSERT_NE(tile_at, std::string::npos);
    const std::string flag_bytes = std::string("flag") + std::string("\x04\0\0\0bool\x01\0\0\0\x01", 13);
    const auto flag_at = bytes.find(flag_bytes);
    ASSERT_NE(flag_at, std::string::npos);
    EXPECT_EQ(uos::read_vdb_grid(write_bytes("bool_ok.vdb", bytes), "")->tree().activeTileCount(), 1u);

    std::string bad_tile = bytes;
    bad_tile[tile_at + 16] = char(254);
    EXPECT_NE(expect_read_error(write_bytes("bad_tile.vdb", bad_tile)).find("active flag is neither 0 nor 1"),
              std::string::npos);
    std::string bad_flag = bytes;
    bad_flag[flag_at + flag_bytes.size() - 1] = char(254);
    EXPECT_NE(expect_uos_error(write_bytes("bad_flag.vdb", bad_flag)).find("neither 0 nor 1"), std::string::npos);
}

TEST(VdbWrite, WrittenGridReadsBackAndAFailedWriteKeepsTheFile) {
    uos::init_openvdb();
    auto sphere = tools::createLevelSetSphere<FloatGrid>(1.0f, Vec3f(0.5f, 0, 0), 0.1f);
    sphere->setName("ball");
    const std::string path = (uos::test::vdb_temp_dir() / "written.vdb").string();
    uos::write_vdb_grid(path, sphere);
    const auto back = uos::read_vdb_grid(path, "ball");
    EXPECT_EQ(back->activeVoxelCount(), sphere->activeVoxelCount());
    EXPECT_EQ(back->getGridClass(), GRID_LEVEL_SET);
    const auto names = uos::list_vdb_grids(path);
    ASSERT_EQ(names.size(), 1u);
    EXPECT_EQ(names[0].first, "ball");
    // Over an existing file: the new grid replaces it whole.
    auto small = tools::createLevelSetSphere<FloatGrid>(0.5f, Vec3f(0, 0, 0), 0.1f);
    small->setName("small");
    uos::write_vdb_grid(path, small);
    ASSERT_EQ(uos::list_vdb_grids(path).size(), 1u);
    EXPECT_EQ(uos::list_vdb_grids(path)[0].first, "small");
    // A path that cannot be written (its folder is missing) names it, and the other file stays.
    const std::string before = read_bytes(path);
    const std::string bad = (uos::test::vdb_temp_dir() / "missing" / "x.vdb").string();
    try {
        uos::write_vdb_grid(bad, sphere);
        ADD_FAILURE() << "no error for " << bad;
    } catch (const uos::Error& e) {
        EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
    EXPECT_EQ(read_bytes(path), before);
    EXPECT_FALSE(fs::exists(bad));
}
