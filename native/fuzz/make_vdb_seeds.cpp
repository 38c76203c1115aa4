// Writes the seed files of fuzz_vdb into the folder given as argument (scripts/fuzz_seeds.py
// calls it: there is no Python OpenVDB module on Debian 12 and the uos CLI does not write
// .vdb files): small level sets and fog volumes, float, double and half-stored values, with
// and without compression, several grids in one file, and a file with only a vector grid.
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <cstdio>
#include <string>

#include "uos/core/volume_grid.h"

namespace {

void write(const std::string& path, const openvdb::GridPtrVec& grids, std::uint32_t compression,
           bool half = false) {
    for (const auto& g : grids) g->setSaveFloatAsHalf(half);
    openvdb::io::File file(path);
    file.setCompression(compression);
    file.write(grids);
    file.close();
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUTPUT_FOLDER\n", argv[0]);
        return 2;
    }
    const std::string dir = argv[1];
    uos::init_openvdb();
    using namespace openvdb;

    // Every grid lies inside one top-level node (index coordinates 0..4095), so a file holds
    // one root child: its masks alone are 9 KB, and without COMPRESS_ACTIVE_MASK its 32^3 tile
    // values another 128 KB (over the fuzzers' 64 KB -max_len).
    const std::uint32_t mask = io::COMPRESS_ACTIVE_MASK;

    // A level set sphere of radius 3 voxels (narrow band 2 voxels).
    FloatGrid::Ptr ls = tools::createLevelSetSphere<FloatGrid>(3.0f, Vec3f(12, 12, 12), 1.0f, 2.0f);
    ls->setName("sphere");
    write(dir + "/level_set_mask.vdb", {ls}, mask);
    write(dir + "/level_set_zip.vdb", {ls}, io::COMPRESS_ZIP | mask);
    write(dir + "/level_set_half.vdb", {ls}, mask, true);
#ifdef OPENVDB_USE_BLOSC
    write(dir + "/level_set_blosc.vdb", {ls}, io::COMPRESS_BLOSC | mask);
#endif

    // A fog volume: a 4 x 4 x 4 box of density 1 (one leaf), with a transform and metadata.
    FloatGrid::Ptr fog = FloatGrid::create(0.0f);
    fog->setName("density");
    fog->setGridClass(GRID_FOG_VOLUME);
    fog->setTransform(math::Transform::createLinearTransform(0.25));
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            for (int k = 0; k < 4; ++k) fog->tree().setValue(Coord(i, j, k), 1.0f);
    fog->insertMeta("note", StringMetadata("fuzz seed"));
    write(dir + "/fog_mask.vdb", {fog}, mask);

    // A double grid (read as float), and a constant tile.
    DoubleGrid::Ptr dbl = DoubleGrid::create(0.0);
    dbl->setName("double_density");
    dbl->tree().setValue(Coord(1, 2, 3), 0.75);
    dbl->tree().setValue(Coord(50, 0, 9), 2.0);
    write(dir + "/double_mask.vdb", {dbl}, mask);
    FloatGrid::Ptr tile = FloatGrid::create(0.0f);
    tile->setName("tile");
    tile->tree().addTile(1, Coord(0, 0, 0), 1.0f, true);
    write(dir + "/tile_mask.vdb", {tile}, mask);

    // Several grids in one file: a vector grid first, then a float and a double.
    Vec3SGrid::Ptr vel = Vec3SGrid::create(Vec3s(0, 0, 0));
    vel->setName("velocity");
    vel->tree().setValue(Coord(0, 0, 0), Vec3s(1, 0, 0));
    write(dir + "/multi_mask.vdb", {vel, fog, dbl}, mask);
    write(dir + "/vector_only.vdb", {vel}, mask);

    // An empty float grid.
    FloatGrid::Ptr empty = FloatGrid::create(0.0f);
    empty->setName("empty");
    write(dir + "/empty_grid.vdb", {empty}, io::COMPRESS_NONE);
    write(dir + "/empty_grid_zip.vdb", {empty}, io::COMPRESS_ZIP);
    return 0;
}
