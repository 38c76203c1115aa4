#include "uos/convert/internal/point_splats.h"

#include <CGAL/Kd_tree.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/pca_estimate_normals.h>
#include <CGAL/property_map.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <utility>

#include "uos/convert/internal/delaunay_spheres.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using K = CGAL::Simple_cartesian<double>;
using KdTraits = CGAL::Search_traits_3<K>;
using KdTree = CGAL::Kd_tree<KdTraits>;
using NeighbourSearch = CGAL::Orthogonal_k_neighbor_search<KdTraits>;

}  // namespace

std::vector<double> point_areas(const std::vector<Vec3>& points, int k) {
    if (k < 1) throw Error("point areas need k >= 1 neighbours, got " + std::to_string(k));
    const auto distinct = distinct_point_indices(points);
    if (distinct.size() < 2) throw Error("at least 2 distinct points are needed to estimate their areas");
    std::vector<K::Point_3> pts;
    pts.reserve(distinct.size());
    for (auto i : distinct) pts.emplace_back(points[i].x(), points[i].y(), points[i].z());
    KdTree tree(pts.begin(), pts.end());
    tree.build();
    const unsigned kk = unsigned(std::min<std::size_t>(std::size_t(k), distinct.size() - 1));
    std::vector<double> areas(points.size(), 0.0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, distinct.size(), 256), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            NeighbourSearch search(tree, pts[i], kk + 1);  // the point itself comes first
            double d2 = 0;
            for (const auto& [q, qd2] : search) d2 = std::max(d2, qd2);
            areas[distinct[i]] = M_PI * d2 / double(kk);
        }
    });
    return areas;
}

std::vector<Vec3> outward_normals(const RangeScan& scan, std::size_t* estimated, int k) {
    std::vector<Vec3> normals = scan.directions;
    std::vector<std::size_t> viewed;
    for (std::size_t i = 0; i < scan.size(); ++i)
        if (scan.view[i] >= 0) viewed.push_back(i);
    if (estimated) *estimated = viewed.size();
    if (viewed.empty()) return normals;
    if (scan.size() < 3) throw Error("normals cannot be fitted to fewer than 3 points");
    // Fitted over every point (a viewed point's neighbours may have normals of their own).
    using PointNormal = std::pair<K::Point_3, K::Vector_3>;
    std::vector<PointNormal> pn(scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i)
        pn[i].first = K::Point_3(scan.points[i].x(), scan.points[i].y(), scan.points[i].z());
    CGAL::pca_estimate_normals<CGAL::Parallel_if_available_tag>(
        pn, unsigned(std::min<std::size_t>(std::size_t(k), scan.size() - 1)),
        CGAL::parameters::point_map(CGAL::First_of_pair_property_map<PointNormal>())
            .normal_map(CGAL::Second_of_pair_property_map<PointNormal>()));
    for (auto i : viewed) {
        Vec3 n(pn[i].second.x(), pn[i].second.y(), pn[i].second.z());
        const double len = n.norm();
        if (!(len > 0) || !std::isfinite(len)) {
            n = scan.directions[i];  // no plane fits (collinear neighbours): the view direction
        } else {
            n /= len;
            if (n.dot(scan.directions[i]) < 0) n = -n;  // a surface faces the viewer that saw it
        }
        normals[i] = n;
    }
    return normals;
}

TriangleMesh oriented_point_splats(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                   const std::vector<double>& areas) {
    if (points.size() != normals.size() || points.size() != areas.size())
        throw Error("splats need as many normals and areas as points");
    TriangleMesh mesh;
    mesh.vertices.reserve(4 * points.size());
    mesh.triangles.reserve(2 * points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        const double n_len = normals[i].norm();
        if (!(areas[i] > 0) || !(n_len > 0)) continue;
        const Vec3 n = normals[i] / n_len;
        // u, v, n right-handed, so (p0, p1, p2) turns counter-clockwise about n.
        const Vec3 u = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
        const Vec3 v = n.cross(u);
        const double h = 0.5 * std::sqrt(areas[i]);
        const auto base = std::uint32_t(mesh.vertices.size());
        mesh.vertices.push_back(points[i] - h * u - h * v);
        mesh.vertices.push_back(points[i] + h * u - h * v);
        mesh.vertices.push_back(points[i] + h * u + h * v);
        mesh.vertices.push_back(points[i] - h * u + h * v);
        mesh.triangles.push_back({base, base + 1, base + 2});
        mesh.triangles.push_back({base, base + 2, base + 3});
    }
    return mesh;
}

double oriented_points_volume(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                              const std::vector<double>& areas) {
    Vec3 c = Vec3::Zero();
    double total = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        c += areas[i] * points[i];
        total += areas[i];
    }
    if (!(total > 0)) return 0.0;
    c /= total;
    double volume = 0;
    for (std::size_t i = 0; i < points.size(); ++i) volume += areas[i] * (points[i] - c).dot(normals[i]);
    return volume / 3.0;
}

}  // namespace uos
