#include "uos/convert/internal/boundary_points.h"

#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>


#include "uos/core/error.h"

namespace uos {

std::vector<Vec3> boundary_points(const VolumeGrid& volume, const Progress& progress) {
    if (!volume.grid) throw Error("boundary points: no grid");
    const openvdb::FloatGrid* grid = volume.grid.get();
    openvdb::FloatGrid::Ptr voxelized;
    if (grid->tree().hasActiveTiles()) {  // active tiles hold many voxels: expand them
        voxelized = grid->deepCopy();
        voxelized->tree().voxelizeActiveTiles();
        grid = voxelized.get();
    }
    const auto& xform = grid->transform();
    openvdb::tree::LeafManager<const openvdb::FloatTree> leaves(grid->tree());
    const std::size_t nleaves = leaves.leafCount();
    std::vector<std::vector<Vec3>> per_leaf(nleaves);
    progress.report("boundary points", 0.0);
    const float iso = volume.threshold;
    static const openvdb::Coord steps[6] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1},
                                             {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};

    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nleaves, 64), [&](const auto& range) {
        openvdb::FloatGrid::ConstAccessor acc = grid->getConstAccessor();
        for (std::size_t li = range.begin(); li != range.end(); ++li) {
            auto& out = per_leaf[li];
            for (auto it = leaves.leaf(li).cbeginValueOn(); it; ++it) {
                const openvdb::Coord a = it.getCoord();
                const float va = *it;
                const bool ina = volume.inside(va);
                for (int d = 0; d < 6; ++d) {
                    const openvdb::Coord b = a + steps[d];
                    const bool b_on = acc.isValueOn(b);
                    // Each active-active pair once (from its lower voxel); active-inactive always.
                    if (d >= 3 && b_on) continue;
                    const float vb = acc.getValue(b);
                    if (volume.inside(vb) == ina) continue;
                    const double t = static_cast<double>(iso - va) / static_cast<double>(vb - va);
                    const openvdb::Vec3d ijk(a.x() + t * steps[d].x(), a.y() + t * steps[d].y(),
                                             a.z() + t * steps[d].z());
                    const openvdb::Vec3d w = xform.indexToWorld(ijk);
                    out.emplace_back(w.x(), w.y(), w.z());
                }
            }
        }
    });
    std::size_t total = 0;
    for (const auto& v : per_leaf) total += v.size();
    std::vector<Vec3> points;
    points.reserve(total);
    for (const auto& v : per_leaf) points.insert(points.end(), v.begin(), v.end());
    progress.report("boundary points", 1.0);
    return points;
}

}  // namespace uos
