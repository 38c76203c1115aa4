// Pieces of the budget fit shared by its balanced (fit_spheres.cpp) and conservative
// (conservative_fit.cpp) passes (internal to the library).
#pragma once
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "uos/core/sphere_set.h"
#include "uos/core/triangle_mesh.h"

namespace uos::detail {

using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using TriIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, TriIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

inline Point to_point(const Vec3& v) { return Point(v.x(), v.y(), v.z()); }
inline Vec3 to_vec(const Point& p) { return Vec3(p.x(), p.y(), p.z()); }

/// The mesh as an AABB tree: exact distances, and a side from the closest face's normal.
class MeshDistance {
public:
    explicit MeshDistance(const TriangleMesh& mesh) {
        triangles_.reserve(mesh.triangles.size());
        for (const auto& t : mesh.triangles) {
            const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
            triangles_.emplace_back(to_point(a), to_point(b), to_point(c));
            normals_.push_back((b - a).cross(c - a));
        }
        tree_.insert(triangles_.begin(), triangles_.end());
        tree_.build();
        tree_.accelerate_distance_queries();
    }
    double distance(const Vec3& p) const { return std::sqrt(tree_.squared_distance(to_point(p))); }
    /// Signed distance, > 0 outside: the side is that of the closest face (right except near
    /// saddle vertices, where the distance is small anyway).
    double signed_distance(const Vec3& p) const {
        const auto hit = tree_.closest_point_and_primitive(to_point(p));
        const Vec3 q = to_vec(hit.first);
        const double d = (p - q).norm();
        const auto face = std::size_t(hit.second - triangles_.begin());
        return (p - q).dot(normals_[face]) >= 0 ? d : -d;
    }

private:
    std::vector<Triangle> triangles_;
    std::vector<Vec3> normals_;
    Tree tree_;
};

struct Ball {
    Vec3 c;
    double r;
};

/// For each sample, the signed distance to the union of @p balls and the ball it is
/// nearest to in that sense (the smallest |p - c| - r).
struct Nearest {
    std::vector<double> d;
    std::vector<std::uint32_t> owner;
};

Nearest nearest_balls(const std::vector<Vec3>& samples, const std::vector<Ball>& balls);

/// Shrink each ball (largest first, twice over) to the farthest sample only it holds with
/// @p margin, never below @p floor[j]: every sample held with the margin stays held.
void shrink_keeping_cover(std::vector<Ball>& balls, const std::vector<double>& floor,
                          const std::vector<Vec3>& samples, double margin);

SphereSet to_sphere_set(const std::vector<Ball>& balls);

/// One damped, max-weighted least-squares move of every ball's surface towards the
/// residuals: near.d[i] at mesh sample i (for its ball near.owner[i]) and
/// union_residual[q] at union sample q (for the ball it lies on); > 0 moves outwards.
std::vector<Ball> refine_step(const std::vector<Ball>& balls, const std::vector<Vec3>& samples, const Nearest& near,
                              const std::vector<Vec3>& union_samples, const std::vector<std::uint32_t>& union_owner,
                              const std::vector<double>& union_residual, double scale, double step_limit);

}  // namespace uos::detail
