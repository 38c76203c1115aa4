// Blobby surfaces: a soft-object field accumulated on an OpenVDB grid, then volumeToMesh.
#include "uos/blobby_mesh.h"

#include <openvdb/openvdb.h>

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
    // as in a level set, and volumeToMesh's orientation matches the union's.
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
    auto acc = grid->getAccessor();
    constexpr double kIso = 0.5;
    const std::size_t n = spheres.size();
    const std::size_t step = n / 32 + 1;
    progress.report("field", 0.0);
    for (std::size_t i = 0; i < n; ++i) {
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
        if ((i + 1) % step == 0) progress.report("field", double(i + 1) / double(n));
    }
    progress.report("field", 1.0);
    progress.report("mesh", 0.0);
    TriangleMesh mesh = grid_surface(*grid, -kIso, options.adaptivity);
    progress.report("mesh", 1.0);
    if (mesh.triangles.empty()) throw Error("blobby mesh: no surface at voxel size " + std::to_string(voxel));
    return mesh;
}

}  // namespace uos
