#include "uos/convert/ray_cast_sampling.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/boost/iterator/counting_iterator.hpp>
#include <CGAL/property_map.h>
#include <CGAL/Simple_cartesian.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <sstream>

#include "core/number_text.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Triangle = K::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

constexpr int kMaxViews = 1000;

std::string fmt(double x) { return detail::number_text(x); }

/// Two unit vectors completing @p d to a right-handed orthonormal frame.
void frame(const Vec3& d, Vec3& u, Vec3& v) {
    const Vec3 helper = std::abs(d.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    u = d.cross(helper).normalized();
    v = d.cross(u);
}

}  // namespace

std::vector<Vec3> view_directions(int count) {
    if (count < 2) throw Error("at least 2 view directions are needed, got " + std::to_string(count));
    if (count > kMaxViews)
        throw Error("at most " + std::to_string(kMaxViews) + " view directions, got " + std::to_string(count));
    std::vector<Vec3> out;
    if (count == 6 || count == 14 || count == 26) {
        for (int a = 0; a < 3; ++a)
            for (int s : {1, -1}) {
                Vec3 d = Vec3::Zero();
                d[a] = s;
                out.push_back(d);
            }
        if (count >= 14)
            for (int x : {1, -1})
                for (int y : {1, -1})
                    for (int z : {1, -1}) out.push_back(Vec3(x, y, z).normalized());
        if (count == 26)
            for (int a = 0; a < 3; ++a)
                for (int s : {1, -1})
                    for (int t : {1, -1}) {
                        Vec3 d = Vec3::Zero();
                        d[(a + 1) % 3] = s;
                        d[(a + 2) % 3] = t;
                        out.push_back(d.normalized());
                    }
        return out;
    }
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < count; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / count;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        out.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
    }
    return out;
}

double ray_spacing(const TriangleMesh& mesh, const RayCastOptions& options) {
    if (options.spacing != 0.0) {
        if (!(options.spacing > 0) || !std::isfinite(options.spacing))
            throw Error("ray spacing must be a positive number, got " + fmt(options.spacing));
        return options.spacing;
    }
    if (options.resolution < 2)
        throw Error("resolution must be at least 2, got " + std::to_string(options.resolution));
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const double longest = (hi - lo).maxCoeff();
    if (!(longest > 0)) throw Error("the mesh is a single point: its bounding box has zero size");
    return longest / options.resolution;
}

std::size_t thicken_two_sided(RangeScan& scan, const std::vector<Vec3>& surface_normals, double thickness,
                              double spacing) {
    if (surface_normals.size() != scan.points.size() || scan.directions.size() != scan.points.size())
        throw Error("thicken_two_sided: one surface normal and one direction per point are needed");
    if (!(thickness > 0) || !(spacing > 0) || scan.points.size() < 2) return 0;
    using Point = K::Point_3;
    std::vector<Point> pts;
    pts.reserve(scan.points.size());
    for (const auto& p : scan.points) pts.emplace_back(p.x(), p.y(), p.z());
    using Map = CGAL::Pointer_property_map<Point>::type;
    using Traits = CGAL::Search_traits_adapter<std::size_t, Map, CGAL::Search_traits_3<K>>;
    using Tree = CGAL::Kd_tree<Traits>;
    using Sphere = CGAL::Fuzzy_sphere<Traits>;
    const Map map = CGAL::make_property_map(pts);
    Tree tree(boost::counting_iterator<std::size_t>(0), boost::counting_iterator<std::size_t>(pts.size()),
              typename Tree::Splitter(), Traits(map));
    tree.build();
    std::vector<std::uint8_t> two_sided(pts.size(), 0);
    const double plane = 0.5 * spacing;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pts.size(), 1024), [&](const auto& range) {
        std::vector<std::size_t> near;
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            near.clear();
            tree.search(std::back_inserter(near), Sphere(pts[i], 1.5 * spacing, 0.0, Traits(map)));
            const Vec3 &p = scan.points[i], &n = surface_normals[i];
            const double side = n.dot(scan.directions[i]);
            for (std::size_t j : near) {
                const Vec3& q = scan.points[j];
                const Vec3& m = surface_normals[j];
                const double align = n.dot(m);  // > 0: the two normals point the same way
                // Each point's side is judged by its own triangle (reliable at grazing views).
                if (std::abs(align) > 0.7071 && std::abs((q - p).dot(n)) <= plane &&
                    side * (align > 0 ? 1.0 : -1.0) * m.dot(scan.directions[j]) < 0) {
                    two_sided[i] = 1;
                    break;
                }
            }
        }
    });
    std::size_t moved = 0;
    for (std::size_t i = 0; i < pts.size(); ++i)
        if (two_sided[i]) {
            scan.points[i] += 0.5 * thickness * scan.directions[i];
            ++moved;
        }
    return moved;
}

RangeScan ray_cast_mesh(const TriangleMesh& mesh, const RayCastOptions& options, const Progress& progress) {
    validate_mesh(mesh, "mesh");
    if (!(options.memory_limit_gb > 0))
        throw Error("memory limit must be a positive number of GB, got " + fmt(options.memory_limit_gb));
    if (!std::isfinite(options.shell_thickness))
        throw Error("shell thickness must be a finite number, got " + fmt(options.shell_thickness));
    const auto directions = view_directions(options.views);
    const double h = ray_spacing(mesh, options);
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const Vec3 center = 0.5 * (lo + hi);
    const double radius = 0.5 * (hi - lo).norm();
    const long long side = static_cast<long long>(std::ceil(2.0 * radius / h)) + 1;
    // Every hit becomes a boundary point; the Delaunay step needs about 2 kB per point.
    const double max_points = double(directions.size()) * M_PI * radius * radius / (h * h);
    if (max_points * 2048.0 > options.memory_limit_gb * 1e9 || side > (1 << 20))
        throw Error("ray spacing " + fmt(h) + " over a model " + fmt(2 * radius) + " across would make up to " +
                    fmt(max_points) + " points from " + std::to_string(directions.size()) +
                    " views, over the memory limit of " + fmt(options.memory_limit_gb) +
                    " GB: use a larger spacing, a lower resolution or fewer views");

    std::vector<Triangle> triangles;
    triangles.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
        const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
        if ((b - a).cross(c - a).squaredNorm() == 0.0) continue;  // degenerate: nothing to hit
        triangles.emplace_back(K::Point_3(a.x(), a.y(), a.z()), K::Point_3(b.x(), b.y(), b.z()),
                               K::Point_3(c.x(), c.y(), c.z()));
    }
    if (triangles.empty()) throw Error("every triangle of the mesh is degenerate (zero area)");
    Tree tree(triangles.begin(), triangles.end());
    tree.build();

    RangeScan scan;
    scan.spacing = h;
    std::vector<Vec3> normals;  // of the triangle each point lies on
    const double start = radius + 2.0 * h;
    for (std::size_t k = 0; k < directions.size(); ++k) {
        progress.report("ray casting", double(k) / double(directions.size()));
        const Vec3 d = directions[k];
        Vec3 u, v;
        frame(d, u, v);
        // A different sub-spacing shift per view (the R2 low-discrepancy sequence), so that
        // opposite views of a thin sheet do not sample the same points.
        const double su = std::fmod(0.5 + 0.7548776662466927 * double(k), 1.0) * h;
        const double sv = std::fmod(0.5 + 0.5698402909980532 * double(k), 1.0) * h;
        const Vec3 corner = center + start * d - radius * u - radius * v;
        std::vector<std::vector<Vec3>> rows(static_cast<std::size_t>(side));
        std::vector<std::vector<Vec3>> row_normals(static_cast<std::size_t>(side));
        tbb::parallel_for(tbb::blocked_range<long long>(0, side, 8), [&](const auto& range) {
            for (long long i = range.begin(); i != range.end(); ++i) {
                auto& hits = rows[std::size_t(i)];
                auto& hit_normals = row_normals[std::size_t(i)];
                for (long long j = 0; j < side; ++j) {
                    const double x = double(i) * h + su - radius, y = double(j) * h + sv - radius;
                    if (x * x + y * y > (radius + h) * (radius + h)) continue;
                    const Vec3 o = corner + (double(i) * h + su) * u + (double(j) * h + sv) * v;
                    const K::Ray_3 ray(K::Point_3(o.x(), o.y(), o.z()), K::Vector_3(-d.x(), -d.y(), -d.z()));
                    const auto hit = tree.first_intersection(ray);
                    if (!hit) continue;
                    const Triangle& tri = *hit->second;
                    const K::Vector_3 nv = CGAL::cross_product(tri[1] - tri[0], tri[2] - tri[0]);
                    const Vec3 normal = Vec3(nv.x(), nv.y(), nv.z()).normalized();
                    if (const auto* p = boost::get<K::Point_3>(&hit->first)) {
                        hits.emplace_back(p->x(), p->y(), p->z());
                        hit_normals.push_back(normal);
                    } else if (const auto* s = boost::get<K::Segment_3>(&hit->first)) {
                        // The ray runs inside a triangle's plane: take the end it meets first.
                        const Vec3 a(s->source().x(), s->source().y(), s->source().z());
                        const Vec3 b(s->target().x(), s->target().y(), s->target().z());
                        hits.push_back((a - o).squaredNorm() <= (b - o).squaredNorm() ? a : b);
                        hit_normals.push_back(normal);
                    }
                }
            }
        });
        for (std::size_t r = 0; r < rows.size(); ++r)
            for (std::size_t c = 0; c < rows[r].size(); ++c) {
                const Vec3& p = rows[r][c];
                normals.push_back(row_normals[r][c]);
                scan.points.push_back(p);
                scan.directions.push_back(d);
                scan.view.push_back(static_cast<std::int32_t>(k));
            }
        ScanView view;
        view.direction = d;
        scan.views.push_back(view);
    }
    progress.report("ray casting", 1.0);
    if (scan.points.size() < 4)
        throw Error("the rays hit the model " + std::to_string(scan.points.size()) +
                    " times: use a smaller ray spacing (higher resolution)");
    if (options.shell_thickness >= 0)
        thicken_two_sided(scan, normals, options.shell_thickness > 0 ? options.shell_thickness : 2.0 * h, h);
    return scan;
}

}  // namespace uos
