#include "uos/measure/volume_overlap.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "core/number_text.h"
#include "uos/core/error.h"
#include "uos/core/mesh_to_level_set.h"
#include "uos/core/mesh_topology.h"

// Both solids are sampled at the centres of one grid of cubic cells (the voxel centres of
// the mesh's level set), each sample standing for its cell's volume h^3.
//
// Accuracy: a cell's sample is wrong by at most h^3, and only in a cell that the solid's
// boundary passes through; such a cell's centre lies within half a cell diagonal
// (delta = h sqrt(3) / 2) of the boundary. Those candidates are counted exactly: for the
// mesh, |level set| < delta (exact distances in the narrow band); for the union, no ball
// holds the centre deeper than delta (the distance to the union's boundary from inside is
// at least that depth) yet some ball grown by delta holds it. With dM, dU, dI the candidate
// volumes of the mesh, the union and either (for the intersection), the stated bound is
//   |d iou| <= ((M + U) dI + I (dM + dU)) / (M + U - I)^2,
// a worst case, about area * h / volume; on smooth shapes the boundary cells' errors
// largely cancel and the actual error is far smaller.

namespace uos {
namespace {

constexpr std::uint8_t kInside = 1;  // inside some ball
constexpr std::uint8_t kDeep = 2;    // deeper than delta inside some ball
constexpr std::uint8_t kNear = 4;    // inside some ball grown by delta

struct Counts {
    std::uint64_t mesh = 0, spheres = 0, both = 0, mesh_cut = 0, union_cut = 0, any_cut = 0;
    float lowest = std::numeric_limits<float>::infinity();  // least level-set value sampled
    void add(const Counts& o) {
        lowest = std::min(lowest, o.lowest);
        mesh += o.mesh, spheres += o.spheres, both += o.both;
        mesh_cut += o.mesh_cut, union_cut += o.union_cut, any_cut += o.any_cut;
    }
};


std::string number(double x) { return detail::number_text(x, 6); }

/// The spheres and the mesh in cell units about the middle of their bounds (OpenVDB refuses
/// voxel sizes below about 1e-8 and its grid coordinates are 32-bit): x' = (x - o) / h, and
/// the sample grid (at integer coordinates, the level set's voxel centres, one cell of
/// margin). Refuses work beyond the stated limits.
struct CellUnits {
    double world_h = 0;  ///< the cell size in model units
    SphereSet spheres;
    TriangleMesh mesh;
    std::int64_t first[3] = {0, 0, 0}, count[3] = {0, 0, 0};
};

CellUnits to_cell_units(const SphereSet& input, const TriangleMesh& mesh, double cell_size) {
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    for (Eigen::Index i = 0; i < input.radii.size(); ++i) {
        const Vec3 c = input.centers.row(i).transpose();
        lo = lo.cwiseMin(c - Vec3::Constant(input.radii[i]));
        hi = hi.cwiseMax(c + Vec3::Constant(input.radii[i]));
    }
    CellUnits u;
    u.world_h = cell_size > 0 ? cell_size : (hi - lo).maxCoeff() / 256.0;
    if (!(u.world_h > 0)) throw Error("volume overlap: the mesh and the spheres have zero extent");
    // Identical or nearly identical spheres (within 1e-6 of a cell of a larger one: far below
    // the stated accuracy) are sampled once; each ball costs the cube of its size in cells.
    const SphereSet merged = merge_within(input, 1e-6 * u.world_h);
    const Vec3 o = 0.5 * (lo + hi);
    u.spheres.centers = (merged.centers.rowwise() - o.transpose()) / u.world_h;
    u.spheres.radii = merged.radii / u.world_h;
    u.mesh = mesh;
    for (Vec3& v : u.mesh.vertices) v = (v - o) / u.world_h;
    lo = (lo - o) / u.world_h;
    hi = (hi - o) / u.world_h;
    double work = 0.0;
    for (Eigen::Index i = 0; i < u.spheres.radii.size(); ++i) work += std::pow(2.0 * u.spheres.radii[i] + 3.0, 3);
    if (work > 2e11) {  // about 2.5 minutes (a dense bunny of 200,000 spheres: 4e10, 30 s)
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "volume overlap: at cell size %.3g the spheres would fill about %.3g cells (over 2e11): "
                      "simplify them first or use a larger cell size",
                      u.world_h, work);
        throw Error(buf);
    }
    double cells = 1;
    for (int a = 0; a < 3; ++a) {
        u.first[a] = std::int64_t(std::floor(lo[a])) - 1;
        u.count[a] = std::int64_t(std::ceil(hi[a])) + 1 - u.first[a] + 1;
        cells *= double(u.count[a]);
    }
    if (cells > std::ldexp(1.0, 31))
        throw Error("volume overlap: cell size " + number(u.world_h) + " needs " + number(cells) +
                    " cells, over 2^31; use a larger cell size");
    return u;
}

/// The balls that reach each x-slab of samples (grown by @p delta), as compressed rows:
/// slab i holds members[start[i] .. start[i + 1]).
struct SlabMembers {
    std::vector<std::size_t> start;
    std::vector<std::uint32_t> members;
};

SlabMembers balls_per_slab(const CellUnits& u, double delta) {
    const std::int64_t nx = u.count[0];
    SlabMembers out;
    out.start.assign(std::size_t(nx) + 1, 0);
    auto slab_range = [&](Eigen::Index s, std::int64_t& a, std::int64_t& b) {
        const double cx = u.spheres.centers(s, 0), R = u.spheres.radii[s] + delta;
        a = std::max<std::int64_t>(0, std::int64_t(std::ceil(cx - R)) - u.first[0]);
        b = std::min<std::int64_t>(nx - 1, std::int64_t(std::floor(cx + R)) - u.first[0]);
    };
    for (Eigen::Index s = 0; s < u.spheres.radii.size(); ++s) {
        std::int64_t a, b;
        slab_range(s, a, b);
        for (auto i = a; i <= b; ++i) ++out.start[std::size_t(i) + 1];
    }
    for (std::size_t i = 0; i < std::size_t(nx); ++i) out.start[i + 1] += out.start[i];
    out.members.resize(out.start.back());
    std::vector<std::size_t> fill(out.start.begin(), out.start.end() - 1);
    for (Eigen::Index s = 0; s < u.spheres.radii.size(); ++s) {
        std::int64_t a, b;
        slab_range(s, a, b);
        for (auto i = a; i <= b; ++i) out.members[fill[std::size_t(i)]++] = std::uint32_t(s);
    }
    return out;
}

/// The flags (kInside, kDeep, kNear) of slab @p i's samples, ny x nz in @p mask.
void rasterize_slab(const CellUnits& u, const SlabMembers& slabs, std::int64_t i, double delta,
                    std::vector<std::uint8_t>& mask) {
    const std::int64_t ny = u.count[1], nz = u.count[2];
    std::fill(mask.begin(), mask.end(), std::uint8_t(0));
    const double x = double(u.first[0] + i);
    for (std::size_t e = slabs.start[std::size_t(i)]; e < slabs.start[std::size_t(i) + 1]; ++e) {
        const Eigen::Index s = slabs.members[e];
        const double r = u.spheres.radii[s], dx = x - u.spheres.centers(s, 0);
        const double cy = u.spheres.centers(s, 1), cz = u.spheres.centers(s, 2);
        const double radius[3] = {r, r - delta, r + delta};
        const std::uint8_t bit[3] = {kInside, kDeep, kNear};
        const double outer2 = radius[2] * radius[2] - dx * dx;
        if (outer2 <= 0) continue;
        const double rho = std::sqrt(outer2);
        const auto j0 = std::max<std::int64_t>(0, std::int64_t(std::ceil(cy - rho)) - u.first[1]);
        const auto j1 = std::min<std::int64_t>(ny - 1, std::int64_t(std::floor(cy + rho)) - u.first[1]);
        for (auto j = j0; j <= j1; ++j) {
            const double dy = double(u.first[1] + j) - cy;
            std::uint8_t* row = mask.data() + std::size_t(j * nz);
            for (int q = 0; q < 3; ++q) {
                if (radius[q] <= 0) continue;
                const double w2 = radius[q] * radius[q] - dx * dx - dy * dy;
                if (w2 <= 0) continue;
                const double w = std::sqrt(w2);
                const auto k0 = std::max<std::int64_t>(0, std::int64_t(std::ceil(cz - w)) - u.first[2]);
                const auto k1 = std::min<std::int64_t>(nz - 1, std::int64_t(std::floor(cz + w)) - u.first[2]);
                for (auto k = k0; k <= k1; ++k) row[k] |= bit[q];
            }
        }
    }
}

/// Every sample's counts: in the mesh (level set < 0), in the union, in both, and the
/// candidates of each boundary (see the accuracy note above), slab by slab.
Counts count_samples(const CellUnits& u, const openvdb::FloatGrid& grid, double delta, const Progress& progress) {
    const openvdb::Vec3d idx = grid.transform().worldToIndex(
        openvdb::Vec3d(double(u.first[0]), double(u.first[1]), double(u.first[2])));
    const openvdb::Coord offset(int(std::lround(idx.x())), int(std::lround(idx.y())), int(std::lround(idx.z())));
    const SlabMembers slabs = balls_per_slab(u, delta);
    const std::int64_t nx = u.count[0], ny = u.count[1], nz = u.count[2];
    tbb::enumerable_thread_specific<std::vector<std::uint8_t>> masks;
    Counts total;
    const std::int64_t chunk = std::max<std::int64_t>(1, nx / 32);
    for (std::int64_t begin = 0; begin < nx; begin += chunk) {
        progress.report("overlap", double(begin) / double(nx));
        const Counts part = tbb::parallel_reduce(
            tbb::blocked_range<std::int64_t>(begin, std::min(nx, begin + chunk), 1), Counts{},
            [&](const tbb::blocked_range<std::int64_t>& range, Counts acc) {
                auto& mask = masks.local();
                mask.resize(std::size_t(ny * nz));
                openvdb::FloatGrid::ConstAccessor access = grid.getConstAccessor();
                for (std::int64_t i = range.begin(); i != range.end(); ++i) {
                    rasterize_slab(u, slabs, i, delta, mask);
                    for (std::int64_t j = 0; j < ny; ++j)
                        for (std::int64_t k = 0; k < nz; ++k) {
                            const float v = access.getValue(openvdb::Coord(offset.x() + int(i), offset.y() + int(j),
                                                                           offset.z() + int(k)));
                            const std::uint8_t m = mask[std::size_t(j * nz + k)];
                            const bool in_mesh = v < 0, in_union = m & kInside;
                            const bool mesh_cut = std::abs(v) < delta, union_cut = (m & kNear) && !(m & kDeep);
                            acc.lowest = std::min(acc.lowest, v);
                            acc.mesh += in_mesh;
                            acc.spheres += in_union;
                            acc.both += in_mesh && in_union;
                            acc.mesh_cut += mesh_cut;
                            acc.union_cut += union_cut;
                            acc.any_cut += mesh_cut || union_cut;
                        }
                }
                return acc;
            },
            [](Counts a, const Counts& b) {
                a.add(b);
                return a;
            });
        total.add(part);
    }
    return total;
}

/// Volumes, IoU and its bound from the counts, a cell being @p world_h on a side.
VolumeOverlap overlap_of(const Counts& total, double world_h) {
    const double cell = world_h * world_h * world_h;
    VolumeOverlap out;
    out.cell_size = world_h;
    out.mesh_volume = double(total.mesh) * cell;
    out.union_volume = double(total.spheres) * cell;
    out.intersection = double(total.both) * cell;
    const double M = out.mesh_volume, U = out.union_volume, I = out.intersection, W = M + U - I;
    out.iou = I / W;
    const double dM = double(total.mesh_cut) * cell, dU = double(total.union_cut) * cell,
                 dI = double(total.any_cut) * cell;
    out.accuracy = std::min(1.0, ((M + U) * dI + I * (dM + dU)) / (W * W));
    return out;
}

}  // namespace

VolumeOverlap union_mesh_overlap(const SphereSet& input, const TriangleMesh& mesh, double cell_size,
                                 const Progress& progress) {
    validate_mesh(mesh, "volume overlap mesh");
    validate_spheres(input, "volume overlap");
    if (!(cell_size >= 0) || !std::isfinite(cell_size))
        throw Error("volume overlap: cell size must be 0 (automatic) or positive, got " + std::to_string(cell_size));
    progress.report("overlap", 0.0);
    require_closed_mesh(mesh, "volume overlap");
    const CellUnits u = to_cell_units(input, mesh, cell_size);
    // The mesh's solid, as the sign of its level set at the cell size (1 in cell units).
    const Progress level_set = progress.slice(0.0, 0.3);
    const auto grid = mesh_to_level_set(u.mesh, 1.0, Progress([&](const std::string&, double f) {
                                            return level_set.report("overlap", f), true;  // one stage name
                                        }));
    const Counts total = count_samples(u, *grid, 0.5 * std::sqrt(3.0), progress.slice(0.3, 1.0));
    if (!(total.lowest < -0.5))  // no sample half a cell deep: flat, or leaked through
        throw Error("volume overlap: the mesh encloses no volume at cell size " + number(u.world_h) +
                    ": is it flat, or thinner than a cell?");
    const VolumeOverlap out = overlap_of(total, u.world_h);
    progress.report("overlap", 1.0);
    return out;
}

}  // namespace uos
