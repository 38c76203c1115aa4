#include "uos/convert/internal/delaunay_spheres.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <numeric>
#include <tuple>

#include "uos/core/error.h"

namespace uos {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K>;
using Cb = CGAL::Delaunay_triangulation_cell_base_3<K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Parallel_tag>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;
using Point = K::Point_3;

}  // namespace

std::vector<std::uint32_t> distinct_point_indices(const std::vector<Vec3>& points) {
    std::vector<std::uint32_t> order(points.size());
    std::iota(order.begin(), order.end(), 0u);
    auto key = [&](std::uint32_t i) {
        return std::make_tuple(points[i].x(), points[i].y(), points[i].z(), i);
    };
    tbb::parallel_sort(order.begin(), order.end(),
                       [&](std::uint32_t a, std::uint32_t b) { return key(a) < key(b); });
    std::vector<std::uint32_t> keep;
    keep.reserve(order.size());
    for (std::size_t k = 0; k < order.size(); ++k)
        if (k == 0 || points[order[k]] != points[order[k - 1]]) keep.push_back(order[k]);
    std::sort(keep.begin(), keep.end());
    return keep;
}

std::vector<DelaunaySphere> delaunay_spheres(const std::vector<Vec3>& points, const Progress& progress) {
    if (points.size() >= std::numeric_limits<std::uint32_t>::max())
        throw Error("delaunay: too many points (" + std::to_string(points.size()) + ")");
    // The triangulation takes most of the time; the circumspheres the rest.
    const Progress triangulation = progress.slice(0.0, 0.85), circumspheres = progress.slice(0.85, 1.0);
    triangulation.report("delaunay", 0.0);
    const auto keep = distinct_point_indices(points);
    if (keep.size() < 4)
        throw Error("delaunay: needs at least 4 distinct boundary points, got " + std::to_string(keep.size()));

    std::vector<std::pair<Point, std::uint32_t>> input;
    input.reserve(keep.size());
    CGAL::Bbox_3 box;
    for (auto i : keep) {
        input.emplace_back(Point(points[i].x(), points[i].y(), points[i].z()), i);
        box += input.back().first.bbox();
    }
    Delaunay::Lock_data_structure locks(box, 50);
    Delaunay dt(&locks);
    // Inserted in interleaved chunks (every k-th point), with a report after each, so that a
    // cancel is seen within a fraction of a second. The Delaunay triangulation does not depend
    // on the insertion order (CGAL's symbolic perturbation settles degenerate cases), so the
    // cells are those of one insertion of every point.
    const std::size_t chunks = std::clamp<std::size_t>(input.size() / 100000, 1, 16);
    std::vector<std::pair<Point, std::uint32_t>> chunk;
    chunk.reserve(input.size() / chunks + 1);
    for (std::size_t k = 0; k < chunks; ++k) {
        chunk.clear();
        for (std::size_t i = k; i < input.size(); i += chunks) chunk.push_back(input[i]);
        dt.insert(chunk.begin(), chunk.end());
        triangulation.report("delaunay", k + 1 == chunks ? 1.0 : double(k + 1) / double(chunks));
    }
    if (dt.dimension() < 3) throw Error("delaunay: all boundary points are coplanar");

    circumspheres.report("circumspheres", 0.0);
    std::vector<Delaunay::Cell_handle> cells;
    cells.reserve(dt.number_of_finite_cells());
    for (auto c : dt.finite_cell_handles()) cells.push_back(c);
    std::vector<DelaunaySphere> spheres(cells.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.size(), 4096), [&](const auto& range) {
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
            const auto c = cells[k];
            DelaunaySphere& s = spheres[k];
            // Vertices in index order, so that the floating-point circumcentre does not
            // depend on how the (thread-dependent) cell happens to list them.
            std::array<int, 4> order{0, 1, 2, 3};
            std::sort(order.begin(), order.end(),
                      [&](int l, int r) { return c->vertex(l)->info() < c->vertex(r)->info(); });
            const Point* p[4];
            for (int j = 0; j < 4; ++j) {
                const auto v = c->vertex(order[j]);
                s.vertices[j] = v->info();
                p[j] = &v->point();
            }
            const Point centre = CGAL::circumcenter(*p[0], *p[1], *p[2], *p[3]);
            s.center = Vec3(centre.x(), centre.y(), centre.z());
            s.radius = std::sqrt(CGAL::squared_distance(centre, *p[0]));
        }
    });
    // Sort by defining vertices so that the output order does not depend on threads.
    tbb::parallel_sort(spheres.begin(), spheres.end(),
                       [](const DelaunaySphere& l, const DelaunaySphere& r) { return l.vertices < r.vertices; });
    circumspheres.report("circumspheres", 1.0);
    return spheres;
}

}  // namespace uos
