#include "uos/convert/internal/winding_number_solid.h"

#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/Morphology.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <functional>
#include <atomic>
#include <cmath>
#include <memory>

#include "core/parallel_batches.h"
#include "uos/core/error.h"
#include "uos/convert/internal/fast_winding_number.h"
#include "uos/convert/internal/mesh_orientation.h"
#include "uos/core/volume_grid.h"
#include "core/stage_timer.h"
#include "core/vdb_interrupter.h"

namespace uos {
namespace {

using Leaf = openvdb::FloatTree::LeafNodeType;
using MaskLeaf = openvdb::BoolTree::LeafNodeType;
constexpr double kExactVoxels = 1.75;  // nearer voxels get their own w; sqrt(3) < 1.75 (see sign_block)
constexpr double kFastBeta = 1.2;      // first pass; re-evaluated at the asked beta when near 1/2
constexpr double kRefine = 0.15;       // |w - 1/2| below this is re-evaluated
constexpr double kBlockMargin = 0.15;  // a block is uniform when its samples are this far from 1/2
constexpr double kClearlyInside = 0.75;  // w above this: a surface nearby bounds a solid
constexpr std::size_t kBatch = 256;    // blocks between progress reports

/// w at a voxel centre: a cheap pass, and the accurate one where the sign is in doubt.
struct WindingSampler {
    const FastWindingNumber& w;
    double voxel;
    double beta;
    double operator()(const openvdb::Coord& c) const {
        const Vec3 p = Vec3(c.x(), c.y(), c.z()) * voxel;
        const double fast = w(p, kFastBeta);
        return std::abs(fast - 0.5) < kRefine ? w(p, beta) : fast;
    }
};

/// One signed 8^3 block and its mask of clearly-inside voxels.
struct SignedBlock {
    std::unique_ptr<Leaf> values;
    std::unique_ptr<MaskLeaf> clearly_inside;
    bool has_inside = false;
    std::size_t evaluations = 0;
};

/// Sign every voxel of the block at @p origin by w > 1/2. A voxel active in @p band (its
/// unsigned distance d) keeps |value| = d, so the surface stays where the triangles are;
/// the others get (1/2 - w) scaled to the band width. Voxels nearer than kExactVoxels to a
/// triangle get their own w; the others take w of the voxel with even coordinates at or
/// below them (within sqrt 3 voxels, so no triangle lies between the two: the sign can only
/// differ across the smooth w = 1/2 surface that spans a hole, where it is approximate).
SignedBlock sign_block(const openvdb::Coord& origin, const Leaf* band, const WindingSampler& sample,
                       float background) {
    SignedBlock block;
    block.values = std::make_unique<Leaf>(origin, background, false);
    block.clearly_inside = std::make_unique<MaskLeaf>(origin, false, false);
    const float exact = float(kExactVoxels * sample.voxel);
    double parent[4][4][4];
    bool known[4][4][4] = {};
    for (openvdb::Index off = 0; off < Leaf::SIZE; ++off) {
        const openvdb::Coord c = block.values->offsetToGlobalCoord(off);
        const bool in_band = band && band->isValueOn(off);
        const float d = in_band ? band->getValue(off) : background;
        double w;
        if (in_band && d < exact) {
            w = sample(c);
            ++block.evaluations;
        } else {
            const openvdb::Coord l = c - origin;
            const int i = l.x() >> 1, j = l.y() >> 1, k = l.z() >> 1;
            if (!known[i][j][k]) {
                parent[i][j][k] = sample(origin + openvdb::Coord(2 * i, 2 * j, 2 * k));
                known[i][j][k] = true;
                ++block.evaluations;
            }
            w = parent[i][j][k];
        }
        const float value = in_band ? (w > 0.5 ? -d : d)
                                    : float(std::clamp((0.5 - w) * 2.0 * background, -double(background),
                                                       double(background)));
        if (value < 0) block.has_inside = true;
        if (w > kClearlyInside) block.clearly_inside->setValueOn(off, true);
        block.values->setValueOn(off, value);
    }
    return block;
}

/// Band blocks and grid slabs cost milliseconds each: small batches, one item per task.
void batched(std::size_t n, const Progress& progress, const std::string& stage, double from, double to,
             const std::function<void(std::size_t)>& body) {
    detail::parallel_batches(n, stage, progress, body, from, to, {kBatch, 16, 4 * kBatch, 1});
}

}  // namespace

WindingSolid winding_number_solid(const TriangleMesh& mesh, const WindingSolidOptions& options,
                                  const Progress& progress) {
    init_openvdb();
    const double voxel = options.voxel_size;
    if (!(voxel > 0) || !std::isfinite(voxel))
        throw Error("winding number solid: voxel size must be positive, got " + std::to_string(voxel));
    if (!std::isfinite(options.shell_thickness))
        throw Error("shell thickness must be a finite number, got " + std::to_string(options.shell_thickness));
    const bool shells = options.shell_thickness >= 0;
    const double thickness = options.shell_thickness > 0 ? options.shell_thickness : 2.0 * voxel;
    const double half = 0.5 * thickness;
    // The band reaches 2 voxels past the shells' surface, and at least 3 voxels.
    const double band_voxels = std::max(3.0, shells ? std::ceil(half / voxel) + 2.0 : 3.0);
    WindingSolid solid;
    detail::StageTimer watch(solid.stage_seconds);

    // Parts of the whole, by their share of the time on CGAL's meshes.
    const Progress orient = progress.slice(0.0, 0.15), band_part = progress.slice(0.15, 0.45),
                   winding = progress.slice(0.45, 0.95), shell_part = progress.slice(0.95, 1.0);
    orient.report("orient", 0.0);
    OrientedMesh oriented;
    if (options.orient) {
        oriented = orient_outward(mesh);
    } else {
        oriented.mesh = mesh;
    }
    solid.parts = oriented.parts;
    solid.flipped_parts = oriented.flipped_parts;
    solid.flipped_faces = oriented.flipped_faces;
    solid.inside_out = oriented.inside_out;
    // Work near the origin, as mesh_to_level_set does (OpenVDB scan-converts in float).
    Vec3 lo, hi;
    mesh_bounds(oriented.mesh, lo, hi);
    if (((hi - lo) / voxel).maxCoeff() > 1e6)
        throw Error(options.subject + " spans over a million voxels of size " + std::to_string(voxel) +
                    "; use a larger voxel size");
    const Vec3 origin = (lo / voxel).array().floor() * voxel;
    TriangleMesh& local = oriented.mesh;
    for (auto& v : local.vertices) v -= origin;
    solid.triangles = local.triangles.size();
    orient.report("orient", 1.0);
    watch.lap("orient");

    // The unsigned distance band (index space = local coordinates / voxel).
    const auto xform = openvdb::math::Transform::createLinearTransform(voxel);
    openvdb::FloatGrid::Ptr band;
    {
        std::vector<openvdb::Vec3s> points;
        points.reserve(local.vertices.size());
        for (const auto& v : local.vertices) points.emplace_back(float(v.x()), float(v.y()), float(v.z()));
        std::vector<openvdb::Vec3I> triangles;
        triangles.reserve(local.triangles.size());
        for (const auto& t : local.triangles) triangles.emplace_back(t[0], t[1], t[2]);
        detail::VdbInterrupter interrupter(band_part, "distance band");
        band = openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(interrupter, *xform, points, triangles,
                                                                               {}, float(band_voxels));
        interrupter.rethrow();
    }
    if (band->activeVoxelCount() == 0) throw Error(options.subject + " has no area");
    watch.lap("distance band");

    const FastWindingNumber w(local, options.beta);
    const WindingSampler sample{w, voxel, options.beta};
    watch.lap("winding tree");

    const float background = float(band_voxels * voxel);
    auto out = openvdb::FloatGrid::create(background);
    auto& tree = out->tree();
    openvdb::BoolTree clearly(false);
    std::atomic<bool> any_inside{false};
    std::atomic<std::size_t> evaluations{0};

    std::vector<const Leaf*> band_leaves;
    for (auto it = band->tree().cbeginLeaf(); it; ++it) band_leaves.push_back(it.getLeaf());
    std::vector<SignedBlock> blocks(band_leaves.size());
    batched(band_leaves.size(), winding, "winding number", 0.0, 0.8, [&](std::size_t i) {
        blocks[i] = sign_block(band_leaves[i]->origin(), band_leaves[i], sample, background);
        if (blocks[i].has_inside) any_inside = true;
        evaluations += blocks[i].evaluations;
    });

    // Blocks away from the triangles: uniform ones from their corners and centre.
    const openvdb::CoordBBox box = band->evalActiveVoxelBoundingBox();
    const int D = int(Leaf::DIM);
    const auto floor_block = [D](int x) { return int(std::floor(double(x) / D)) * D; };
    const openvdb::Coord b0(floor_block(box.min().x()) - D, floor_block(box.min().y()) - D,
                            floor_block(box.min().z()) - D);
    const openvdb::Coord b1(floor_block(box.max().x()) + D, floor_block(box.max().y()) + D,
                            floor_block(box.max().z()) + D);
    const int nx = (b1.x() - b0.x()) / D + 1, ny = (b1.y() - b0.y()) / D + 1, nz = (b1.z() - b0.z()) / D + 1;
    const auto corner_index = [&](int i, int j, int k) { return (std::size_t(i) * (ny + 1) + j) * (nz + 1) + k; };
    std::vector<double> corner(std::size_t(nx + 1) * (ny + 1) * (nz + 1));
    batched(std::size_t(nx + 1), winding, "winding number", 0.8, 0.85, [&](std::size_t i) {
        for (int j = 0; j <= ny; ++j)
            for (int k = 0; k <= nz; ++k)
                corner[corner_index(int(i), j, k)] = sample(b0 + openvdb::Coord(D * int(i), D * j, D * k));
    });
    evaluations += corner.size();
    // 0 outside, 1 inside tile, 2 signed voxel by voxel (the w = 1/2 surface spanning a hole),
    // 3 a band block (done above).
    const auto& band_tree = band->tree();
    std::vector<std::uint8_t> state(std::size_t(nx) * ny * nz, 0);
    batched(std::size_t(nx), winding, "winding number", 0.85, 0.9, [&](std::size_t i) {
        for (int j = 0; j < ny; ++j)
            for (int k = 0; k < nz; ++k) {
                const openvdb::Coord o = b0 + openvdb::Coord(D * int(i), D * j, D * k);
                auto& s = state[(i * ny + j) * nz + k];
                if (band_tree.probeConstLeaf(o)) {
                    s = 3;
                    continue;
                }
                double lo_w = 1e9, hi_w = -1e9;
                for (int c = 0; c < 8; ++c) {
                    const double v = corner[corner_index(int(i) + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))];
                    lo_w = std::min(lo_w, v);
                    hi_w = std::max(hi_w, v);
                }
                if (lo_w > 0.5 + kBlockMargin || hi_w < 0.5 - kBlockMargin) {
                    const double centre = sample(o + openvdb::Coord(D / 2, D / 2, D / 2));
                    ++evaluations;
                    lo_w = std::min(lo_w, centre);
                    hi_w = std::max(hi_w, centre);
                }
                s = lo_w > 0.5 + kBlockMargin ? 1 : hi_w < 0.5 - kBlockMargin ? 0 : 2;
            }
    });
    std::vector<openvdb::Coord> spanning;
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j)
            for (int k = 0; k < nz; ++k) {
                const auto s = state[(std::size_t(i) * ny + j) * nz + k];
                const openvdb::Coord o = b0 + openvdb::Coord(D * i, D * j, D * k);
                if (s == 1) {
                    tree.addTile(1, o, -background, false);
                    any_inside = true;
                } else if (s == 2) {
                    spanning.push_back(o);
                }
            }
    std::vector<SignedBlock> spanning_blocks(spanning.size());
    batched(spanning.size(), winding, "winding number", 0.9, 1.0, [&](std::size_t i) {
        spanning_blocks[i] = sign_block(spanning[i], nullptr, sample, background);
        if (spanning_blocks[i].has_inside) any_inside = true;
        evaluations += spanning_blocks[i].evaluations;
    });
    solid.evaluations = evaluations;
    winding.report("winding number", 1.0);
    watch.lap("winding number");

    // Shells: an outside band voxel with no clearly-inside voxel within half the thickness
    // plus 1.5 voxels lies by a surface that bounds nothing (a sheet, a fin, a part thinner
    // than a voxel); its value becomes d - thickness / 2, which unites a shell of that
    // thickness with the solid.
    if (shells) {
        shell_part.report("shells", 0.0);
        for (auto& b : blocks) clearly.addLeaf(b.clearly_inside.release());
        for (auto& b : spanning_blocks) clearly.addLeaf(b.clearly_inside.release());
        clearly.prune();
        openvdb::tools::dilateActiveValues(clearly, int(std::ceil(half / voxel + 1.5)),
                                           openvdb::tools::NN_FACE_EDGE_VERTEX, openvdb::tools::IGNORE_TILES);
        std::atomic<std::size_t> shell_voxels{0};
        const float h = float(half);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks.size(), 16), [&](const auto& r) {
            openvdb::tree::ValueAccessor<const openvdb::BoolTree> near_inside(clearly);
            std::size_t count = 0;
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                Leaf& leaf = *blocks[i].values;
                const Leaf& distance = *band_leaves[i];
                for (auto it = distance.cbeginValueOn(); it; ++it) {
                    const openvdb::Index off = it.pos();
                    if (leaf.getValue(off) < 0 || near_inside.isValueOn(it.getCoord())) continue;
                    const float v = *it - h;
                    leaf.setValueOnly(off, v);
                    if (v < 0) ++count;
                }
            }
            shell_voxels += count;
        });
        solid.shell_voxels = shell_voxels;
        if (solid.shell_voxels > 0) {
            solid.shell_thickness = thickness;
            any_inside = true;
        }
        shell_part.report("shells", 1.0);
        watch.lap("shells");
    }
    for (auto& b : blocks) tree.addLeaf(b.values.release());
    for (auto& b : spanning_blocks) tree.addLeaf(b.values.release());
    band.reset();
    if (!any_inside)
        throw Error(options.subject + " encloses nothing at voxel size " + std::to_string(voxel) +
                    " (its winding number stays below 1/2 everywhere) and has no sheet to thicken");

    auto world = openvdb::math::Transform::createLinearTransform(voxel);
    world->postTranslate(openvdb::Vec3d(origin.x(), origin.y(), origin.z()));
    out->setTransform(world);
    out->setGridClass(openvdb::GRID_LEVEL_SET);
    solid.grid = out;
    return solid;
}

}  // namespace uos
