// Measures the tests share: volume IoU of two unions by a lattice, random surface samples.
#pragma once
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <vector>

#include "uos/sphere_set.h"
#include "uos/triangle_mesh.h"
#include "uos/union_surface.h"

namespace uos::test {

/// Volume IoU of two unions by sampling a lattice of spacing @p cell over their bounds.
inline double union_iou(const SphereSet& a, const SphereSet& b, double cell) {
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const SphereSet* s : {&a, &b})
        for (Eigen::Index i = 0; i < s->centers.rows(); ++i) {
            const Vec3 c = s->centers.row(i).transpose();
            lo = lo.cwiseMin(c - Vec3::Constant(s->radii[i]));
            hi = hi.cwiseMax(c + Vec3::Constant(s->radii[i]));
        }
    const UnionIndex ia(a), ib(b);
    const Eigen::Vector3i n = ((hi - lo) / cell).array().ceil().cast<int>();
    std::atomic<std::size_t> both{0}, either{0};
    tbb::parallel_for(0, n.x(), [&](int i) {
        std::size_t bo = 0, ei = 0;
        for (int j = 0; j < n.y(); ++j)
            for (int k = 0; k < n.z(); ++k) {
                const Vec3 p = lo + cell * Vec3(i + 0.5, j + 0.5, k + 0.5);
                const bool x = ia.inside(p), y = ib.inside(p);
                bo += x && y;
                ei += x || y;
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
