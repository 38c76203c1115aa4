// Measures the tests share: volume IoU of two unions by a lattice, random surface samples.
#pragma once
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <vector>

#include "uos/core/sphere_set.h"
#include "uos/core/triangle_mesh.h"
#include "uos/surface/union_surface.h"

namespace uos::test {

/// Volume IoU of two unions by sampling a lattice of spacing @p cell over their bounds: a
/// point counts as in a union when it lies strictly inside one of its spheres
/// (UnionIndex::inside's test). Each sphere marks the run of points it holds on each lattice
/// row it crosses (the chord's ends found by that test), so the cost is the rows, not the
/// points, the spheres cover.
inline double union_iou(const SphereSet& a, const SphereSet& b, double cell) {
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const SphereSet* s : {&a, &b})
        for (Eigen::Index i = 0; i < s->centers.rows(); ++i) {
            const Vec3 c = s->centers.row(i).transpose();
            lo = lo.cwiseMin(c - Vec3::Constant(s->radii[i]));
            hi = hi.cwiseMax(c + Vec3::Constant(s->radii[i]));
        }
    const Eigen::Vector3i n = ((hi - lo) / cell).array().ceil().cast<int>();
    // The lattice indices along @p axis that [x - h, x + h] may reach, one more each side.
    const auto span = [&](double x, double h, int axis) {
        const int first = int(std::floor((x - h - lo[axis]) / cell - 0.5)) - 1;
        const int last = int(std::ceil((x + h - lo[axis]) / cell - 0.5)) + 1;
        return std::make_pair(std::max(first, 0), std::min(last, n[axis] - 1));
    };
    std::vector<std::vector<std::pair<int, Eigen::Index>>> planes(std::size_t(n.x()));  // (set, sphere)
    for (int t = 0; t < 2; ++t) {
        const SphereSet& s = t ? b : a;
        for (Eigen::Index i = 0; i < s.centers.rows(); ++i) {
            if (!(s.radii[i] > 0)) continue;
            const auto [first, last] = span(s.centers(i, 0), s.radii[i], 0);
            for (int x = first; x <= last; ++x) planes[std::size_t(x)].emplace_back(t, i);
        }
    }
    const auto nz = std::size_t(n.z());
    std::atomic<std::size_t> both{0}, either{0};
    tbb::parallel_for(0, n.x(), [&](int i) {
        // Per set, +1 where a run starts and -1 after it ends, on each row of the plane.
        std::vector<std::int32_t> runs[2];
        for (auto& r : runs) r.assign(std::size_t(n.y()) * (nz + 1), 0);
        for (const auto& [t, sphere] : planes[std::size_t(i)]) {
            const SphereSet& s = t ? b : a;
            const Vec3 c = s.centers.row(sphere).transpose();
            const double r = s.radii[sphere];
            const auto holds = [&](int j, int k) {
                const Vec3 p = lo + cell * Vec3(i + 0.5, j + 0.5, k + 0.5);
                return (p - c).squaredNorm() < r * r;
            };
            const double dx = lo.x() + cell * (i + 0.5) - c.x();
            const auto [j0, j1] = span(c.y(), std::sqrt(std::max(0.0, r * r - dx * dx)), 1);
            for (int j = j0; j <= j1; ++j) {
                const double dy = lo.y() + cell * (j + 0.5) - c.y();
                const double half = std::sqrt(std::max(0.0, r * r - dx * dx - dy * dy));
                auto [k0, k1] = span(c.z(), half, 2);
                while (k0 <= k1 && !holds(j, k0)) ++k0;
                while (k1 >= k0 && !holds(j, k1)) --k1;
                if (k0 > k1) continue;
                // Inside the chord's ends every point is held (the ends are tested exactly;
                // a point between them is deeper inside).
                runs[t][std::size_t(j) * (nz + 1) + std::size_t(k0)] += 1;
                runs[t][std::size_t(j) * (nz + 1) + std::size_t(k1) + 1] -= 1;
            }
        }
        std::size_t bo = 0, ei = 0;
        for (std::size_t j = 0; j < std::size_t(n.y()); ++j) {
            std::int32_t in_a = 0, in_b = 0;
            for (std::size_t k = 0; k < nz; ++k) {
                in_a += runs[0][j * (nz + 1) + k];
                in_b += runs[1][j * (nz + 1) + k];
                bo += in_a > 0 && in_b > 0;
                ei += in_a > 0 || in_b > 0;
            }
        }
        both += bo;
        either += ei;
    });
    return either ? double(both) / double(either) : 0.0;
}

/// Random points on the triangles of @p mesh (area-weighted); @p normals, when given,
/// receives each point's unit triangle normal (right-handed).
inline std::vector<Vec3> surface_samples(const TriangleMesh& mesh, std::size_t count, unsigned seed,
                                         std::vector<Vec3>* normals = nullptr) {
    std::vector<double> cumulative;
    double total = 0;
    for (const auto& t : mesh.triangles) {
        total += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).norm();
        cumulative.push_back(total);
    }
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Vec3> out;
    if (normals) normals->clear();
    for (std::size_t s = 0; s < count; ++s) {
        const auto f = std::size_t(std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) -
                                   cumulative.begin());
        const auto& t = mesh.triangles[std::min(f, mesh.triangles.size() - 1)];
        const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
        double x = u(rng), y = u(rng);
        if (x + y > 1) x = 1 - x, y = 1 - y;
        out.push_back(a + x * (b - a) + y * (c - a));
        if (normals) normals->push_back((b - a).cross(c - a).normalized());
    }
    return out;
}

}  // namespace uos::test
