#include "uos/core/volume_grid.h"

#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/Stream.h>
#include <openvdb/tools/Dense.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>

#include "uos/core/error.h"
#include "uos/core/output_path.h"
#include "core/vdb_layout.h"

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

/// The value type of a grid type, or the type itself when OpenVDB does not know it.
std::string value_type(const std::string& grid_type) {
    if (!openvdb::GridBase::isRegistered(grid_type)) return grid_type;
    return openvdb::GridBase::createGrid(grid_type)->valueType();
}

/// The grids in io::File's order: its descriptor map sorts them by name (stable for equal names).
std::vector<const VdbGridLayout*> listed_grids(const VdbLayout& layout) {
    std::vector<const VdbGridLayout*> out;
    for (const auto& g : layout.grids) out.push_back(&g);
    std::stable_sort(out.begin(), out.end(),
                     [](const VdbGridLayout* a, const VdbGridLayout* b) { return a->name < b->name; });
    return out;
}

/// The grid @p name selects, as io::File::findDescriptor picks it: the first grid of that
/// name, or for "name[N]" the one whose unique name matches.
const VdbGridLayout* find_grid(const VdbLayout& layout, const std::string& name) {
    using openvdb::io::GridDescriptor;
    const std::string unique = GridDescriptor::stringAsUniqueName(name);
    std::vector<const VdbGridLayout*> range;
    for (const auto& g : layout.grids)
        if (g.name == name) range.push_back(&g);
    if (range.empty())
        for (const auto& g : layout.grids)
            if (g.name == GridDescriptor::stripSuffix(unique)) range.push_back(&g);
    if (range.empty()) return nullptr;
    if (name == unique) return range.front();
    for (const auto* g : range)
        if (g->unique_name == unique || g->unique_name == name) return g;
    return nullptr;
}

void append_bytes(std::ifstream& in, std::uint64_t from, std::uint64_t to, std::string& out) {
    if (to <= from) return;
    const std::size_t at = out.size();
    out.resize(at + (to - from));
    in.seekg(std::streamoff(from));
    if (!in.read(out.data() + at, std::streamsize(to - from)))
        throw std::runtime_error("cannot read bytes " + std::to_string(from) + " to " + std::to_string(to));
}

template <typename T>
void append_value(T v, std::string& out) {
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

/// A grid's bytes as io::Stream reads them: its descriptor, then its grid without the
/// delayed-load metadata (OpenVDB trusts the counts inside; only delayed loading uses it).
void append_grid(std::ifstream& in, const VdbGridLayout& g, std::string& out) {
    append_bytes(in, g.begin, g.descriptor_end, out);
    append_bytes(in, g.grid_pos, g.meta_begin, out);
    std::string count_bytes;
    append_bytes(in, g.meta_begin, g.meta_begin + 4, count_bytes);
    std::int32_t count = 0;
    std::memcpy(&count, count_bytes.data(), 4);
    append_value(std::int32_t(count - std::int32_t(g.delayed_load_meta.size())), out);
    std::uint64_t at = g.meta_begin + 4;
    for (const auto& [skip_begin, skip_end] : g.delayed_load_meta) {
        append_bytes(in, at, skip_begin, out);
        at = skip_end;
    }
    append_bytes(in, at, g.end, out);
}

}  // namespace

std::vector<std::pair<std::string, std::string>> list_vdb_grids(const std::string& path) {
    const VdbLayout layout = read_vdb_layout(path);
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto* g : listed_grids(layout)) out.emplace_back(g->name, value_type(g->type));
    return out;
}

openvdb::FloatGrid::Ptr read_vdb_grid(const std::string& path, const std::string& grid_name) {
    const VdbLayout layout = read_vdb_layout(path);
    std::string names;
    std::string chosen = grid_name;
    for (const auto* g : listed_grids(layout)) {
        const std::string type = value_type(g->type);
        names += (names.empty() ? "" : ", ") + g->name + " (" + type + ")";
        if (chosen.empty() && (type == "float" || type == "double")) chosen = g->name;
    }
    if (layout.grids.empty()) throw Error(path + ": the file holds no grids");
    if (chosen.empty()) throw Error(path + ": no scalar (float or double) grid; grids: " + names);
    const VdbGridLayout* grid = find_grid(layout, chosen);
    if (!grid) throw Error(path + ": no grid named '" + chosen + "'; grids: " + names);
    const std::string type = value_type(grid->type);
    if (openvdb::GridBase::isRegistered(grid->type) && type != "float" && type != "double")
        throw Error(path + ": grid '" + chosen + "' holds " + type +
                    " values; a scalar float or double grid is needed");
    const VdbGridLayout* parent = nullptr;
    if (!grid->instance_parent.empty()) {
        for (const auto& g : layout.grids)
            if (g.unique_name == grid->instance_parent) parent = &g;
        if (!parent || !parent->instance_parent.empty())
            throw Error(path + ": cannot read grid '" + chosen + "': it shares the tree of grid '" +
                        openvdb::io::GridDescriptor::nameAsString(grid->instance_parent) +
                        "', which the file does not hold");
        if (parent->type != grid->type)
            throw Error(path + ": cannot read grid '" + chosen + "': it shares the tree of grid '" +
                        openvdb::io::GridDescriptor::nameAsString(grid->instance_parent) +
                        "', of another type (" + parent->type + ")");
    }

    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open the file");
    openvdb::GridBase::Ptr base;
    try {
        // Only checked bytes reach OpenVDB: the header, no file metadata, then the grid
        // (after its instance parent). Any read past them throws at once.
        in.exceptions(std::ios::failbit | std::ios::badbit);
        std::string data;
        append_bytes(in, 0, layout.file_meta_begin, data);
        append_value(std::int32_t(0), data);
        append_value(std::int32_t(parent ? 2 : 1), data);
        // The transform and tree of each grid io::Stream reads are walked first: OpenVDB
        // allocates what each compressed chunk claims and blosc trusts its chunk header.
        auto append_checked = [&](const VdbGridLayout& g) {
            append_grid(in, g, data);
            if (g.type == "Tree_float_5_4_3" || g.type == "Tree_double_5_4_3")  // else Stream refuses it
                check_vdb_tree(path, layout, g, data.data() + data.size() - (g.end - g.meta_end));
        };
        if (parent) append_checked(*parent);
        append_checked(*grid);
        std::istringstream is(std::move(data));
        is.exceptions(std::ios::failbit | std::ios::badbit | std::ios::eofbit);
        openvdb::io::Stream stream(is, /*delayLoad=*/false);
        auto grids = stream.getGrids();
        if (!grids || grids->empty() || !grids->back()) throw std::runtime_error("no grid was read");
        base = grids->back();
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw Error(path + ": cannot read grid '" + chosen +
                    "': the file claims more data than memory allows (a damaged file?)");
    } catch (const std::ios_base::failure&) {
        throw Error(path + ": cannot read grid '" + chosen +
                    "': its data ends early or does not match its type (a damaged file?)");
    } catch (const std::exception& e) {
        throw Error(path + ": cannot read grid '" + chosen + "': " + e.what());
    }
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

void write_vdb_grid(const std::string& path, openvdb::GridBase::ConstPtr grid) {
    init_openvdb();
    // io::File writes by path: to the temporary file, renamed into place.
    replace_output_file(path, OutputKind::Volume, [&](const std::string& temp) {
        openvdb::io::File(temp).write(openvdb::GridCPtrVec{grid});
        return true;
    });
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
    if (!std::isfinite(origin[0]) || !std::isfinite(origin[1]) || !std::isfinite(origin[2]))
        throw Error("dense grid: the origin must be finite");
    if (!std::isfinite(background)) throw Error("dense grid: the background value must be finite");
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
