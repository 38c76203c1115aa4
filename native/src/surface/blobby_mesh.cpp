// Blobby surfaces: a soft-object field accumulated on an OpenVDB grid, then volumeToMesh.
#include "uos/surface/blobby_mesh.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "surface/grid_surface.h"
#include "core/number_text.h"
#include "uos/core/error.h"
#include "uos/surface/union_mesh.h"

namespace uos {

namespace {

/// Atoms: the spheres, with those whose centre and radius agree to within the tolerance
/// merged into one atom at their mean, weighted by how many it stands for (the field is a
/// sum, so k identical atoms are one atom of k times the weight).
struct Atoms {
    SphereSet spheres;
    std::vector<double> count;
};

Atoms merge_atoms(const SphereSet& input, double tolerance) {
    Atoms atoms;
    const double cell = tolerance / 2.0;
    bool usable = tolerance > 0 && std::isfinite(tolerance) && input.size() > 1;
    for (Eigen::Index i = 0; usable && i < input.radii.size(); ++i)
        usable = input.centers.row(i).cwiseAbs().maxCoeff() / cell < 1e18 && input.radii[i] / cell < 1e18;
    if (!usable) {
        atoms.spheres = input;
        atoms.count.assign(input.size(), 1.0);
        return atoms;
    }
    std::map<std::array<std::int64_t, 4>, std::size_t> slot;
    std::vector<Vec3> sum_c;
    std::vector<double> sum_r;
    for (Eigen::Index i = 0; i < input.radii.size(); ++i) {
        std::array<std::int64_t, 4> key;
        for (int d = 0; d < 3; ++d) key[std::size_t(d)] = std::int64_t(std::floor(input.centers(i, d) / cell));
        key[3] = std::int64_t(std::floor(input.radii[i] / cell));
        const auto [it, fresh] = slot.emplace(key, sum_r.size());
        if (fresh) {
            sum_c.push_back(Vec3::Zero());
            sum_r.push_back(0.0);
            atoms.count.push_back(0.0);
        }
        sum_c[it->second] += input.centers.row(i).transpose();
        sum_r[it->second] += input.radii[i];
        atoms.count[it->second] += 1.0;
    }
    if (sum_r.size() == input.size()) {
        atoms.spheres = input;
        return atoms;
    }
    for (std::size_t k = 0; k < sum_r.size(); ++k) {
        sum_c[k] /= atoms.count[k];
        sum_r[k] /= atoms.count[k];
    }
    atoms.spheres = make_sphere_set(sum_c, sum_r);
    return atoms;
}

}  // namespace

double soft_object_kernel(double a) {
    if (!(a < 1.0)) return 0.0;
    // The same polynomial in u = 1 - a^2: u^2 (5 + 4u) / 9. The expanded form cancels to
    // rounding noise near a = 1 (0 or negative below u of about 1e-8), where a small blend
    // puts every sphere's own surface: its weight 0.5 / C would be infinite.
    const double u = (1.0 - a) * (1.0 + a);
    return u * u * (5.0 + 4.0 * u) / 9.0;
}

TriangleMesh blobby_mesh(const SphereSet& spheres, double blend, const SurfaceMeshOptions& options,
                         const Progress& progress) {
    validate_spheres(spheres, "blobby mesh");
    if (spheres.empty()) throw Error("blobby mesh: the sphere set is empty");
    if (!(blend > 0) || !std::isfinite(blend))
        throw Error("blobby mesh: the blend (radius of influence beyond each sphere) must be > 0, got " +
                    std::to_string(blend));
    // A sphere's weight grows as (r / blend)^2. Below 1e-6 of the radius the blend changes
    // nothing a grid can show, and far below it the float field overflows: refused.
    const double largest = spheres.radii.maxCoeff();
    if (blend < 1e-6 * largest)
        throw Error("blobby mesh: the blend " + detail::number_text(blend) +
                    " is too small for spheres of radius up to " + detail::number_text(largest) +
                    ": it must be at least 1e-6 of it (" + detail::number_text(1e-6 * largest) + ")");
    const double voxel = surface_voxel_size(spheres, options);
    // Identical or nearly identical spheres are splatted once, with their count as weight.
    const Atoms atoms = merge_atoms(spheres, kSurfaceMergeTolerance * voxel);
    const SphereSet& merged = atoms.spheres;
    // The splat visits the bounding cube of each atom's influence.
    check_surface_grid(
        merged, voxel, 1.0, [blend](double r) { return r + blend; },
        [blend, voxel](double rv) { const double side = 2.0 * (rv + blend / voxel) + 2.0; return side * side * side; },
        "blobby mesh");
    // The grid is in voxel units (OpenVDB refuses voxel sizes below about 1e-8) centred on
    // the spheres (its coordinates are 32-bit and its mesh points float).
    const Vec3 origin = surface_grid_origin(merged);
    openvdb::initialize();
    // The field is stored negated (-F, background 0) so that inside is below the isovalue,
    // as in a level set.
    constexpr double kIso = 0.5;
    const auto transform = openvdb::math::Transform::createLinearTransform(1.0);
    // Each thread sums its spheres' kernels into a grid of its own; the grids are added at
    // the end (batches in between report progress from this thread).
    tbb::enumerable_thread_specific<openvdb::FloatGrid::Ptr> partial([] { return openvdb::FloatGrid::create(0.0f); });
    auto splat = [&](openvdb::FloatGrid& grid, std::size_t i) {
        auto acc = grid.getAccessor();
        const Vec3 c = merged.centers.row(Eigen::Index(i)).transpose() - origin;
        const double r = merged.radii[Eigen::Index(i)], big = r + blend;
        const double w = atoms.count[i] * kIso / soft_object_kernel(r / big);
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
    const std::size_t n = merged.size();
    const std::size_t batches = std::min<std::size_t>(16, std::max<std::size_t>(1, n / 64));
    const Progress field = progress.slice(0.0, 0.9), meshing = progress.slice(0.9, 1.0);
    field.report("field", 0.0);
    for (std::size_t b = 0; b < batches; ++b) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(n * b / batches, n * (b + 1) / batches, 8),
                          [&](const auto& range) {
                              openvdb::FloatGrid& grid = *partial.local();
                              for (std::size_t i = range.begin(); i != range.end(); ++i) splat(grid, i);
                          });
        field.report("field", double(b + 1) / double(batches));
    }
    openvdb::FloatGrid::Ptr grid;
    for (auto& g : partial) {
        if (!grid) grid = g;
        else openvdb::tools::compSum(*grid, *g);  // empties g
    }
    grid->setTransform(transform);
    field.report("field", 1.0);
    meshing.report("mesh", 0.0);
    TriangleMesh mesh = grid_surface(*grid, -kIso, options.adaptivity);
    for (Vec3& v : mesh.vertices) v = origin + voxel * v;
    meshing.report("mesh", 1.0);
    if (mesh.triangles.empty()) throw Error("blobby mesh: no surface at voxel size " + detail::number_text(voxel));
    return mesh;
}

}  // namespace uos
