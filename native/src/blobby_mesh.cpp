// Blobby surfaces: a soft-object field accumulated on an OpenVDB grid, then volumeToMesh.
#include "uos/blobby_mesh.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "grid_surface.h"
#include "uos/error.h"
#include "uos/union_mesh.h"

namespace uos {

double soft_object_kernel(double a) {
    if (!(a < 1.0)) return 0.0;
    const double a2 = a * a, a4 = a2 * a2, a6 = a4 * a2;
    return 1.0 - (4.0 / 9.0) * a6 + (17.0 / 9.0) * a4 - (22.0 / 9.0) * a2;
}

TriangleMesh blobby_mesh(const SphereSet& spheres, double blend, const SurfaceMeshOptions& options,
                         const Progress& progress) {
    validate_spheres(spheres, "blobby mesh");
    if (spheres.empty()) throw Error("blobby mesh: the sphere set is empty");
    if (!(blend > 0) || !std::isfinite(blend))
        throw Error("blobby mesh: the blend (radius of influence beyond each sphere) must be > 0, got " +
                    std::to_string(blend));
    const double voxel = surface_voxel_size(spheres, options);
    openvdb::initialize();
    // The field is stored negated (-F, background 0) so that inside is below the isovalue,
    // as in a level set.
    constexpr double kIso = 0.5;
    const auto transform = openvdb::math::Transform::createLinearTransform(voxel);
    // Each thread sums its spheres' kernels into a grid of its own; the grids are added at
    // the end (batches in between report progress from this thread).
    tbb::enumerable_thread_specific<openvdb::FloatGrid::Ptr> partial([] { return openvdb::FloatGrid::create(0.0f); });
    auto splat = [&](openvdb::FloatGrid& grid, std::size_t i) {
        auto acc = grid.getAccessor();
        const Vec3 c = spheres.centers.row(Eigen::Index(i)).transpose();
        const double r = spheres.radii[Eigen::Index(i)], big = r + blend;
        const double w = kIso / soft_object_kernel(r / big);
        const openvdb::Coord lo(int(std::floor((c.x() - big) / voxel)), int(std::floor((c.y() - big) / voxel)),
                                int(std::floor((c.z() - big) / voxel)));
        const openvdb::Coord hi(int(std::ceil((c.x() + big) / voxel)), int(std::ceil((c.y() + big) / voxel)),
                                int(std::ceil((c.z() + big) / voxel)));
        for (int x = lo.x(); x <= hi.x(); ++x)
            for (int y = lo.y(); y <= hi.y(); ++y)
                for (int z = lo.z(); z <= hi.z(); ++z) {
                    const double d = (Vec3(x, y, z) * voxel - c).norm();
                    if (d >= big) continue;
                    const openvdb::Coord ijk(x, y, z);
                    acc.setValue(ijk, acc.getValue(ijk) - float(w * soft_object_kernel(d / big)));
                }
    };
    const std::size_t n = spheres.size();
    const std::size_t batches = std::min<std::size_t>(16, std::max<std::size_t>(1, n / 64));
    progress.report("field", 0.0);
    for (std::size_t b = 0; b < batches; ++b) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(n * b / batches, n * (b + 1) / batches, 8),
                          [&](const auto& range) {
                              openvdb::FloatGrid& grid = *partial.local();
                              for (std::size_t i = range.begin(); i != range.end(); ++i) splat(grid, i);
                          });
        progress.report("field", double(b + 1) / double(batches));
    }
    openvdb::FloatGrid::Ptr grid;
    for (auto& g : partial) {
        if (!grid) grid = g;
        else openvdb::tools::compSum(*grid, *g);  // empties g
    }
    grid->setTransform(transform);
    progress.report("field", 1.0);
    progress.report("mesh", 0.0);
    TriangleMesh mesh = grid_surface(*grid, -kIso, options.adaptivity);
    progress.report("mesh", 1.0);
    if (mesh.triangles.empty()) throw Error("blobby mesh: no surface at voxel size " + std::to_string(voxel));
    return mesh;
}

}  // namespace uos
