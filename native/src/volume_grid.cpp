#include "uos/volume_grid.h"

#include <openvdb/tools/Dense.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>

#include "uos/error.h"

namespace uos {

void init_openvdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

VolumeGrid default_volume(openvdb::FloatGrid::ConstPtr grid) {
    VolumeGrid v;
    const bool level_set = grid->getGridClass() == openvdb::GRID_LEVEL_SET;
    v.rule = level_set ? InsideRule::Below : InsideRule::Above;
    v.threshold = level_set ? 0.0f : 0.5f;
    v.grid = std::move(grid);
    return v;
}

namespace {

/// The opened file (io::File has no move constructor, so it lives on the heap).
std::unique_ptr<openvdb::io::File> open_vdb(const std::string& path) {
    init_openvdb();
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
    auto file = std::make_unique<openvdb::io::File>(path);
    try {
        file->open(false);
    } catch (const std::exception& e) {
        throw Error(path + ": not a readable VDB file (" + e.what() + ")");
    }
    return file;
}

openvdb::GridPtrVecPtr read_metadata(openvdb::io::File& file, const std::string& path) {
    try {
        return file.readAllGridMetadata();
    } catch (const std::exception& e) {
        throw Error(path + ": cannot read the grid list (" + e.what() + ")");
    }
}

}  // namespace

std::vector<std::pair<std::string, std::string>> list_vdb_grids(const std::string& path) {
    auto file = open_vdb(path);
    std::vector<std::pair<std::string, std::string>> out;
    auto grids = read_metadata(*file, path);
    for (const auto& g : *grids) out.emplace_back(g->getName(), g->valueType());
    file->close();
    return out;
}

openvdb::FloatGrid::Ptr read_vdb_grid(const std::string& path, const std::string& grid_name) {
    auto file = open_vdb(path);
    auto grids = read_metadata(*file, path);
    std::string names;
    std::string chosen = grid_name;
    for (const auto& g : *grids) {
        names += (names.empty() ? "" : ", ") + g->getName() + " (" + g->valueType() + ")";
        if (chosen.empty() && (g->valueType() == "float" || g->valueType() == "double"))
            chosen = g->getName();
    }
    if (grids->empty()) throw Error(path + ": the file holds no grids");
    if (chosen.empty()) throw Error(path + ": no scalar (float or double) grid; grids: " + names);
    if (!file->hasGrid(chosen))
        throw Error(path + ": no grid named '" + chosen + "'; grids: " + names);
    openvdb::GridBase::Ptr base;
    try {
        base = file->readGrid(chosen);
    } catch (const std::exception& e) {
        throw Error(path + ": cannot read grid '" + chosen + "': " + e.what());
    }
    file->close();
    if (auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(base)) return fg;
    if (auto dg = openvdb::gridPtrCast<openvdb::DoubleGrid>(base)) {
        auto tree = std::make_shared<openvdb::FloatTree>(dg->tree());
        auto fg = openvdb::FloatGrid::create(tree);
        fg->setTransform(dg->transform().copy());
        fg->setGridClass(dg->getGridClass());
        fg->setName(dg->getName());
        return fg;
    }
    throw Error(path + ": grid '" + chosen + "' holds " + base->valueType() +
                " values; a scalar float or double grid is needed");
}

openvdb::FloatGrid::Ptr grid_from_dense(const float* values, int nx, int ny, int nz,
                                        double voxel_size, const double origin[3],
                                        float background) {
    init_openvdb();
    if (nx < 2 || ny < 2 || nz < 2)
        throw Error("dense grid: needs at least 2 voxels along each axis, got " + std::to_string(nx) +
                    " x " + std::to_string(ny) + " x " + std::to_string(nz));
    if (!(voxel_size > 0) || !std::isfinite(voxel_size))
        throw Error("dense grid: voxel size must be positive and finite");
    const std::size_t n = std::size_t(nx) * std::size_t(ny) * std::size_t(nz);
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(values[i]))
            throw Error("dense grid: value " + std::to_string(i) + " is NaN or infinite");
    const openvdb::CoordBBox box(openvdb::Coord(0, 0, 0), openvdb::Coord(nx - 1, ny - 1, nz - 1));
    // LayoutZYX: z varies fastest, i.e. C order of an (nx, ny, nz) array.
    openvdb::tools::Dense<const float, openvdb::tools::LayoutZYX> dense(box, values);
    auto grid = openvdb::FloatGrid::create(background);
    openvdb::tools::copyFromDense(dense, *grid, 0.0f);
    auto xform = openvdb::math::Transform::createLinearTransform(voxel_size);
    xform->postTranslate(openvdb::Vec3d(origin[0], origin[1], origin[2]));
    grid->setTransform(xform);
    return grid;
}

}  // namespace uos
