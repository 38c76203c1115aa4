// The union's surface: ParticlesToLevelSet, then volumeToMesh.
#include "uos/union_mesh.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/ParticlesToLevelSet.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "grid_surface.h"
#include "uos/error.h"

namespace uos {
namespace {

/// The particle list ParticlesToLevelSet reads: spheres as (position, radius).
struct SphereParticles {
    using PosType = openvdb::Vec3R;
    const SphereSet* s;
    std::size_t size() const { return s->size(); }
    void getPos(std::size_t n, openvdb::Vec3R& p) const {
        p = openvdb::Vec3R(s->centers(Eigen::Index(n), 0), s->centers(Eigen::Index(n), 1), s->centers(Eigen::Index(n), 2));
    }
    void getPosRad(std::size_t n, openvdb::Vec3R& p, openvdb::Real& r) const {
        getPos(n, p);
        r = s->radii[Eigen::Index(n)];
    }
};

}  // namespace

double surface_voxel_size(const SphereSet& spheres, const SurfaceMeshOptions& options) {
    if (!(options.voxel_size >= 0) || !std::isfinite(options.voxel_size))
        throw Error("surface: the voxel size must be >= 0 (0: automatic), got " + std::to_string(options.voxel_size));
    if (!(options.adaptivity >= 0 && options.adaptivity <= 1))
        throw Error("surface: the adaptivity must be in [0, 1], got " + std::to_string(options.adaptivity));
    if (options.voxel_size > 0) return options.voxel_size;
    const Vec3 lo = spheres.centers.colwise().minCoeff().transpose() - Vec3::Constant(spheres.radii.maxCoeff());
    const Vec3 hi = spheres.centers.colwise().maxCoeff().transpose() + Vec3::Constant(spheres.radii.maxCoeff());
    const double diag = (hi - lo).norm();
    return std::max(diag / 600.0, std::min(diag / 200.0, spheres.radii.minCoeff() / 1.5));
}

TriangleMesh union_mesh(const SphereSet& spheres, const SurfaceMeshOptions& options, const Progress& progress) {
    validate_spheres(spheres, "union mesh");
    if (spheres.empty()) throw Error("union mesh: the sphere set is empty");
    const double voxel = surface_voxel_size(spheres, options);
    openvdb::initialize();
    progress.report("rasterize", 0.0);
    auto grid = openvdb::createLevelSet<openvdb::FloatGrid>(voxel, 3.0);
    openvdb::tools::ParticlesToLevelSet<openvdb::FloatGrid> raster(*grid);
    raster.setRmin(0.0);  // keep spheres below 1.5 voxels too (coarsely)
    raster.rasterizeSpheres(SphereParticles{&spheres});
    raster.finalize(true);
    progress.report("rasterize", 1.0);
    progress.report("mesh", 0.0);
    TriangleMesh mesh = grid_surface(*grid, 0.0, options.adaptivity);
    progress.report("mesh", 1.0);
    if (mesh.triangles.empty()) throw Error("union mesh: no surface at voxel size " + std::to_string(voxel));
    return mesh;
}

}  // namespace uos
