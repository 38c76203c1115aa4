// The union's surface: ParticlesToLevelSet, then volumeToMesh.
#include "uos/surface/union_mesh.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/ParticlesToLevelSet.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>

#include "surface/grid_surface.h"
#include "core/number_text.h"
#include "uos/core/error.h"
#include "core/vdb_interrupter.h"

namespace uos {
namespace {

/// The particle list ParticlesToLevelSet reads: spheres as (position, radius) in voxel
/// units about @c origin (OpenVDB's coordinates are 32-bit, its mesh points float and its
/// transforms refuse voxel sizes below about 1e-8).
struct SphereParticles {
    using PosType = openvdb::Vec3R;
    const SphereSet* s;
    Vec3 origin;
    double voxel;
    std::size_t size() const { return s->size(); }
    void getPos(std::size_t n, openvdb::Vec3R& p) const {
        const Vec3 c = (s->centers.row(Eigen::Index(n)).transpose() - origin) / voxel;
        p = openvdb::Vec3R(c.x(), c.y(), c.z());
    }
    void getPosRad(std::size_t n, openvdb::Vec3R& p, openvdb::Real& r) const {
        getPos(n, p);
        r = s->radii[Eigen::Index(n)] / voxel;
    }
};

/// Half-width of the narrow band in voxels (createLevelSet's default).
constexpr double kHalfWidth = 3.0;

std::string number(double x) { return detail::number_text(x, 4); }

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

Vec3 surface_grid_origin(const SphereSet& spheres) {
    if (spheres.empty()) return Vec3::Zero();
    return 0.5 * (spheres.centers.colwise().minCoeff() + spheres.centers.colwise().maxCoeff()).transpose();
}

void check_surface_grid(const SphereSet& spheres, double voxel, double margin,
                        const std::function<double(double)>& reach_of, const std::function<double(double)>& work_of,
                        const char* what) {
    const Vec3 origin = surface_grid_origin(spheres);
    double extent = 0.0, largest = 0.0;
    for (Eigen::Index i = 0; i < spheres.radii.size(); ++i) {
        const double reach = reach_of(spheres.radii[i]);
        extent = std::max(extent, (spheres.centers.row(i).transpose() - origin).cwiseAbs().maxCoeff() + reach);
        largest = std::max(largest, reach);
    }
    // Mesh points are float in voxel units about the origin: keep them to 1/16 voxel.
    if (!(extent / voxel + margin < kMaxSurfaceGridExtent))
        throw Error(std::string(what) + ": the spheres reach " + number(extent) + " from their centre, over " +
                    number(kMaxSurfaceGridExtent) + " voxels of size " + number(voxel) +
                    "; give a coarser voxel size");
    // Work: the voxels visited. Memory: the voxels written (each sphere fills its reach),
    // at most the bounding box's.
    Vec3 lo_c = spheres.centers.colwise().minCoeff().transpose(), hi_c = spheres.centers.colwise().maxCoeff().transpose();
    auto visits = [&](double v) {
        double w = 0.0;
        for (Eigen::Index i = 0; i < spheres.radii.size(); ++i) w += work_of(spheres.radii[i] / v);
        return w;
    };
    auto filled = [&](double v) {
        double f = 0.0;
        for (Eigen::Index i = 0; i < spheres.radii.size(); ++i)
            f += 4.0 / 3.0 * M_PI * std::pow(reach_of(spheres.radii[i]) / v + margin, 3);
        const Vec3 box = (hi_c - lo_c) / v + Vec3::Constant(2.0 * (largest / v + margin));
        return std::min(f, box.prod());
    };
    auto too_much = [&](double v) { return visits(v) > kMaxSurfaceVoxelVisits || filled(v) > kMaxSurfaceVoxels; };
    if (too_much(voxel)) {
        const std::string head =
            std::string(what) + ": at voxel size " + number(voxel) + " the spheres would take about " +
            number(visits(voxel)) + " voxel visits and fill " + number(filled(voxel)) + " voxels (the limits are " +
            number(kMaxSurfaceVoxelVisits) + " and " + number(kMaxSurfaceVoxels) + "): simplify them first";
        // The smallest voxel size within the limits (by bisection: both fall as it grows).
        double lo = voxel, hi = std::max(voxel, largest);
        for (int it = 0; it < 64 && too_much(hi); ++it) hi *= 2.0;
        if (too_much(hi)) throw Error(head);
        for (int it = 0; it < 40; ++it) {
            const double mid = 0.5 * (lo + hi);
            (too_much(mid) ? lo : hi) = mid;
        }
        const double step = std::pow(10.0, std::floor(std::log10(hi)) - 2.0);  // 3 digits, rounded up
        throw Error(head + " or give a voxel size of at least " + number(std::ceil(hi / step) * step));
    }
}

TriangleMesh union_mesh(const SphereSet& spheres, const SurfaceMeshOptions& options, const Progress& progress) {
    validate_spheres(spheres, "union mesh");
    if (spheres.empty()) throw Error("union mesh: the sphere set is empty");
    const double voxel = surface_voxel_size(spheres, options);
    // A sphere below half a voxel is at most one voxel's cube on the grid: when even the
    // largest is, the "surface" would be nothing but such cubes.
    const double largest = spheres.radii.maxCoeff();
    if (largest < 0.5 * voxel)
        throw Error("union mesh: the largest sphere (radius " + number(largest) + ") is under half the voxel size " +
                    number(voxel) + ", so no sphere would keep its shape: give a voxel size of at most " +
                    number(largest) + (options.voxel_size > 0 ? "" : " (the automatic one follows the spheres' spread)"));
    // Spheres within a small fraction of a voxel of a larger one change the surface by less
    // than the mesh can show; identical or nearly identical spheres would otherwise be
    // rasterised one by one (100,000 identical spheres took minutes).
    const SphereSet merged = merge_within(spheres, kSurfaceMergeTolerance * voxel);
    // ParticlesToLevelSet visits the whole bounding cube of each sphere's narrow band.
    check_surface_grid(
        merged, voxel, kHalfWidth, [](double r) { return r; },
        [](double rv) { const double side = 2.0 * (rv + kHalfWidth) + 2.0; return side * side * side; },
        "union mesh");
    const Vec3 origin = surface_grid_origin(merged);
    openvdb::initialize();
    const Progress rasterize = progress.slice(0.0, 0.8), meshing = progress.slice(0.8, 1.0);
    rasterize.report("rasterize", 0.0);
    // The grid is in voxel units (voxel size 1), centred on the spheres.
    auto grid = openvdb::createLevelSet<openvdb::FloatGrid>(1.0, kHalfWidth);
    detail::VdbInterrupter interrupter(rasterize, "rasterize");
    {
        openvdb::tools::ParticlesToLevelSet<openvdb::FloatGrid, void, detail::VdbInterrupter> raster(*grid,
                                                                                                    &interrupter);
        raster.setRmin(0.0);  // keep spheres below 1.5 voxels too (coarsely)
        // and above 100 voxels (OpenVDB's default limit skipped them silently: a large
        // sphere beside tiny ones vanished)
        raster.setRmax(std::numeric_limits<double>::max());
        raster.rasterizeSpheres(SphereParticles{&merged, origin, voxel});
        interrupter.rethrow();
        raster.finalize(true);
    }
    rasterize.report("rasterize", 1.0);
    meshing.report("mesh", 0.0);
    TriangleMesh mesh = grid_surface(*grid, 0.0, options.adaptivity);
    for (Vec3& v : mesh.vertices) v = origin + voxel * v;
    meshing.report("mesh", 1.0);
    if (mesh.triangles.empty()) throw Error("union mesh: no surface at voxel size " + number(voxel));
    return mesh;
}

}  // namespace uos
