#include "uos/convert/internal/classify_by_grid.h"

#include <openvdb/tools/Interpolation.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace uos {

std::vector<std::uint8_t> classify_by_grid(const std::vector<DelaunaySphere>& spheres,
                                           const VolumeGrid& volume) {
    std::vector<std::uint8_t> inside(spheres.size(), 0);
    const auto& grid = *volume.grid;
    const auto& xform = grid.transform();
    const double voxel = xform.voxelSize()[0];
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, spheres.size(), 4096), [&](const auto& range) {
        auto acc = grid.getConstAccessor();
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
            const auto& s = spheres[k];
            if (!std::isfinite(s.radius)) continue;  // a degenerate tetrahedron
            const openvdb::Vec3d c = xform.worldToIndex(openvdb::Vec3d(s.center.x(), s.center.y(), s.center.z()));
            const double r = s.radius / voxel;
            // A sliver's centre can lie beyond the 32-bit index range: far out is background.
            if (!(std::abs(c.x()) < 1e9 && std::abs(c.y()) < 1e9 && std::abs(c.z()) < 1e9)) {
                inside[k] = volume.inside(grid.background()) ? 1 : 0;
                continue;
            }
            const openvdb::Coord nearest(static_cast<openvdb::Int32>(std::lround(c.x())),
                                         static_cast<openvdb::Int32>(std::lround(c.y())),
                                         static_cast<openvdb::Int32>(std::lround(c.z())));
            const double dist = (nearest.asVec3d() - c).length();
            float value;
            if (dist < r * (1.0 - 1e-9) - 1e-9) {
                value = acc.getValue(nearest);  // the sphere holds this voxel
            } else {
                value = openvdb::tools::BoxSampler::sample(acc, c);
            }
            inside[k] = volume.inside(value) ? 1 : 0;
        }
    });
    return inside;
}

}  // namespace uos
