#include "uos/measure/surface_distance.h"

#include <algorithm>
#include <cmath>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Simple_cartesian.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <iterator>

#include "uos/core/error.h"
#include "uos/surface/union_surface.h"

namespace uos {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
using KdTraits = CGAL::Search_traits_3<K>;
using Search = CGAL::Orthogonal_k_neighbor_search<KdTraits>;

}  // namespace

UnionSurfaceSamples union_surface_samples(const SphereSet& spheres, double spacing) {
    if (spheres.empty()) throw Error("surface distance: the sphere set is empty");
    UnionSurfaceSamples samples;
    samples.spacing = spacing;
    samples.points = sample_union_surface(spheres, spacing, &samples.owners);
    if (samples.points.empty()) throw Error("surface distance: the union has no surface samples");
    return samples;
}

SurfaceDistance union_mesh_distance(const SphereSet& spheres, const TriangleMesh& mesh, double spacing,
                                    double mesh_spacing, double far_distance) {
    validate_mesh(mesh, "mesh");
    // A NaN radius would make the union's sampling loop without end.
    validate_spheres(spheres, "surface distance: the spheres");
    if (!(far_distance >= 0)) throw Error("surface distance: far_distance must be >= 0");
    if (!std::isfinite(spacing)) throw Error("surface distance: spacing must be finite");
    if (spacing == 0.0) {  // the default: the union as dense as is affordable, the mesh at 1/500
        if (spheres.size() == 0) throw Error("surface distance: no spheres");
        Vec3 lo, hi;
        mesh_bounds(mesh, lo, hi);
        spacing = default_distance_spacing(spheres, mesh);
        if (mesh_spacing == 0.0) mesh_spacing = (hi - lo).norm() / 500.0;
    }
    if (!(spacing > 0)) throw Error("surface distance: spacing must be positive (0: the default)");
    return union_mesh_distance(union_surface_samples(spheres, spacing), mesh, mesh_spacing, far_distance);
}

SurfaceDistance union_mesh_distance(const UnionSurfaceSamples& samples, const TriangleMesh& mesh,
                                    double mesh_spacing, double far_distance) {
    validate_mesh(mesh, "mesh");
    const auto& union_samples = samples.points;
    const auto& owners = samples.owners;
    if (union_samples.empty()) throw Error("surface distance: the union has no surface samples");
    if (owners.size() != union_samples.size()) throw Error("surface distance: one owner per union sample is needed");
    const double spacing = samples.spacing;
    SurfaceDistance d;
    if (!(mesh_spacing > 0)) mesh_spacing = spacing;
    d.accuracy = std::max(spacing, mesh_spacing);

    std::vector<Triangle> triangles;
    triangles.reserve(mesh.triangles.size());
    std::vector<Point> mesh_points;
    for (const auto& v : mesh.vertices) mesh_points.emplace_back(v.x(), v.y(), v.z());
    for (const auto& t : mesh.triangles)
        triangles.emplace_back(mesh_points[t[0]], mesh_points[t[1]], mesh_points[t[2]]);
    Tree tree(triangles.begin(), triangles.end());
    tree.accelerate_distance_queries();

    d.union_samples = union_samples.size();
    std::vector<double> du(union_samples.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, du.size(), 1024), [&](const auto& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            const Point p(union_samples[i].x(), union_samples[i].y(), union_samples[i].z());
            du[i] = std::sqrt(tree.squared_distance(p));
        }
    });

    // Mesh samples: a grid on each triangle at the spacing, plus the vertices.
    std::vector<std::array<std::size_t, 3>> faces;
    for (const auto& t : mesh.triangles) faces.push_back({t[0], t[1], t[2]});
    std::vector<Point> mesh_samples;
    CGAL::Polygon_mesh_processing::sample_triangle_soup(
        mesh_points, faces, std::back_inserter(mesh_samples),
        CGAL::parameters::use_grid_sampling(true).grid_spacing(mesh_spacing).do_sample_vertices(false));
    std::vector<char> used(mesh_points.size(), 0);
    for (const auto& t : mesh.triangles) used[t[0]] = used[t[1]] = used[t[2]] = 1;
    for (std::size_t i = 0; i < mesh_points.size(); ++i)
        if (used[i]) mesh_samples.push_back(mesh_points[i]);
    d.mesh_samples = mesh_samples.size();
    std::vector<Point> union_pts;
    union_pts.reserve(union_samples.size());
    for (const auto& q : union_samples) union_pts.emplace_back(q.x(), q.y(), q.z());
    const Search::Tree kd(union_pts.begin(), union_pts.end());
    std::vector<double> dm(mesh_samples.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, dm.size(), 1024), [&](const auto& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            Search search(kd, mesh_samples[i], 1);
            dm[i] = std::sqrt(search.begin()->second);
        }
    });

    double sum = 0;
    for (double x : du) { d.union_to_mesh = std::max(d.union_to_mesh, x); sum += x; }
    for (double x : dm) { d.mesh_to_union = std::max(d.mesh_to_union, x); sum += x; }
    d.hausdorff = std::max(d.union_to_mesh, d.mesh_to_union);
    if (far_distance > 0) {
        for (std::size_t i = 0; i < du.size(); ++i)
            if (du[i] > far_distance) d.far_spheres.push_back(owners[i]);
        std::sort(d.far_spheres.begin(), d.far_spheres.end());
        d.far_spheres.erase(std::unique(d.far_spheres.begin(), d.far_spheres.end()), d.far_spheres.end());
    }
    d.mean = sum / double(du.size() + dm.size());
    return d;
}

double default_distance_spacing(const SphereSet& spheres, const TriangleMesh& mesh) {
    validate_mesh(mesh, "mesh");
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const double area = 4.0 * M_PI * spheres.radii.squaredNorm();
    return std::max((hi - lo).norm() / 500.0, std::sqrt(area / 4e6));
}

}  // namespace uos
