// Power-diagram neighbours: the edges of CGAL's regular triangulation of (c, r^2).
#include "uos/power_neighbours.h"


#include <algorithm>
#include <limits>
#include <utility>

#include "indexed_regular_triangulation.h"
#include "uos/error.h"

namespace uos {
namespace {

using power::K;
using power::Regular;
using power::WPoint;

}  // namespace

std::vector<std::vector<std::uint32_t>> power_neighbours(const SphereSet& spheres) {
    validate_spheres(spheres, "power neighbours");
    const std::size_t n = spheres.size();
    if (n >= std::numeric_limits<std::uint32_t>::max()) throw Error("power neighbours: too many spheres");
    std::vector<std::vector<std::uint32_t>> out(n);
    if (n < 2) return out;
    std::vector<std::pair<WPoint, std::uint32_t>> points;
    points.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto c = spheres.centers.row(Eigen::Index(i));
        const double r = spheres.radii[Eigen::Index(i)];
        points.emplace_back(WPoint(K::Point_3(c(0), c(1), c(2)), r * r), std::uint32_t(i));
    }
    // The range insert sorts spatially; with info, duplicates keep one vertex (its info
    // is one of theirs) and hidden points get none.
    Regular rt(points.begin(), points.end());
    for (auto e = rt.finite_edges_begin(); e != rt.finite_edges_end(); ++e) {
        const std::uint32_t i = e->first->vertex(e->second)->info();
        const std::uint32_t j = e->first->vertex(e->third)->info();
        if (i == j) continue;
        out[i].push_back(j);
        out[j].push_back(i);
    }
    for (auto& list : out) {
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
    }
    return out;
}

}  // namespace uos
