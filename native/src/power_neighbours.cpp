// Power-diagram neighbours: the edges of CGAL's regular triangulation of (c, r^2).
#include "uos/power_neighbours.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <limits>
#include <utility>

#include "uos/error.h"

namespace uos {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb0 = CGAL::Regular_triangulation_vertex_base_3<K>;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K, Vb0>;
using Cb = CGAL::Regular_triangulation_cell_base_3<K, CGAL::Triangulation_cell_base_3<K>, CGAL::Discard_hidden_points>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Regular = CGAL::Regular_triangulation_3<K, Tds>;
using WPoint = K::Weighted_point_3;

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
