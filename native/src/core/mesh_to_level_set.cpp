#include "uos/core/mesh_to_level_set.h"

#include <openvdb/tools/MeshToVolume.h>

#include "uos/core/error.h"
#include "uos/core/volume_grid.h"
#include "core/number_text.h"
#include "core/vdb_interrupter.h"

namespace uos {

openvdb::FloatGrid::Ptr mesh_to_level_set(const TriangleMesh& mesh, double voxel_size,
                                          const Progress& progress) {
    init_openvdb();
    validate_mesh(mesh, "mesh to level set");
    if (!(voxel_size > 0) || !std::isfinite(voxel_size))
        throw Error("mesh to level set: voxel size must be positive, got " + std::to_string(voxel_size));
    // Work near the origin: OpenVDB scan-converts in float, which far from the origin
    // (georeferenced or millimetre data) would lose whole voxels.
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    if (((hi - lo) / voxel_size).maxCoeff() > 1e6)
        throw Error("mesh to level set: the mesh spans over a million voxels of size " + std::to_string(voxel_size) +
                    "; use a larger voxel size");
    // The band holds about 6 voxels per voxel face of surface, and the scan conversion
    // several grids besides (measured: over 140 bytes per face): a cap instead of an abort
    // when an allocation fails inside its threads, or the machine running out.
    const double faces = mesh_area(mesh) / (voxel_size * voxel_size);
    if (faces > kMaxLevelSetSurfaceFaces)
        throw Error("mesh to level set: at voxel size " + detail::number_text(voxel_size) + " the surface covers about " +
                    std::to_string(static_cast<long long>(faces)) + " voxel faces, over the " +
                    std::to_string(static_cast<long long>(kMaxLevelSetSurfaceFaces)) +
                    " this takes (over 7 GB): use a voxel size of at least " +
                    detail::number_text(std::sqrt(mesh_area(mesh) / kMaxLevelSetSurfaceFaces)));
    const Vec3 origin = (lo / voxel_size).array().floor() * voxel_size;
    std::vector<openvdb::Vec3s> points;
    points.reserve(mesh.vertices.size());
    for (const auto& w : mesh.vertices) {
        const Vec3 v = w - origin;
        points.emplace_back(float(v.x()), float(v.y()), float(v.z()));
    }
    std::vector<openvdb::Vec3I> triangles;
    triangles.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
    auto xform = openvdb::math::Transform::createLinearTransform(voxel_size);
    detail::VdbInterrupter interrupter(progress, "mesh to level set");
    progress.report("mesh to level set", 0.0);
    auto grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(interrupter, *xform, points, triangles, 3.0f);
    interrupter.rethrow();
    auto world = openvdb::math::Transform::createLinearTransform(voxel_size);
    world->postTranslate(openvdb::Vec3d(origin.x(), origin.y(), origin.z()));
    grid->setTransform(world);
    progress.report("mesh to level set", 1.0);
    return grid;
}

}  // namespace uos
