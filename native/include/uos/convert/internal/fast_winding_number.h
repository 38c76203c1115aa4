/// @file fast_winding_number.h
/// @brief The generalized winding number of a triangle soup (Jacobson, Kavan, Sorkine-Hornung
/// 2013), evaluated fast as in Barill, Dickson, Schmidt, Levin, Jacobson 2018.
///
/// w(q) = (1/4pi) sum over triangles of the signed solid angle the triangle subtends at q.
/// It is 1 inside a closed outward-oriented mesh, 0 outside, 2 where two closed parts
/// overlap, and changes smoothly across holes, so w > 1/2 is an inside test that does not
/// care about holes, soups or overlaps. Orientation matters: an inward-facing part counts -1
/// (see mesh_orientation.h).
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief Signed solid angle of triangle (a, b, c) seen from @p q, in steradians, by Van
/// Oosterom and Strackee's formula; positive when q is behind the triangle (on the side its
/// right-handed normal points away from). 0 for a degenerate triangle or q on its plane (the
/// mean of the two one-sided limits, so a point on a closed surface has w = 1/2).
double triangle_solid_angle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& q);

/// @brief The exact winding number of @p mesh at @p q: the sum over every triangle (the
/// brute-force oracle of the tests; O(triangles)).
double winding_number_exact(const TriangleMesh& mesh, const Vec3& q);

/// @brief A bounding-volume hierarchy over the triangles whose nodes carry the first three
/// terms of the far-field expansion of their triangles' winding number (Barill et al.,
/// "order 3": the dipole sum of area-weighted normals, then the first and second moments of
/// the normals about the node's area-weighted centre, exact for triangles). A query uses a
/// node's expansion when it is farther from the node's centre than beta times the node's
/// radius, and sums the exact solid angles of the triangles of the nearer leaves.
///
/// Error: the truncation error of a node falls as about (1/beta)^4. Measured against brute
/// force on up to 10,000 points around CGAL's bunny, knot and hand (tests/cpp/convert/test_fast_winding_number.cpp):
/// at beta = 2 the mean |w - exact| is about 1e-3 and the largest 6e-3 (stated tolerance
/// 1e-2); at beta = 1.5, 3e-3 and 2e-2; at beta = 3, 2e-4 and 1.2e-3.
class FastWindingNumber {
public:
    /// @param mesh triangles as they are oriented (degenerate ones are ignored).
    /// @param beta accuracy: larger is more exact and slower (Barill et al. use 2).
    /// @throws uos::Error for beta not above 1.
    explicit FastWindingNumber(const TriangleMesh& mesh, double beta = 2.0);

    /// @brief w at @p q (thread-safe).
    double operator()(const Vec3& q) const { return (*this)(q, beta_); }

    /// @brief w at @p q with another accuracy @p beta (> 1; the tree does not depend on it).
    double operator()(const Vec3& q, double beta) const;

    /// @brief w at every point, in parallel (TBB).
    std::vector<double> evaluate(const std::vector<Vec3>& points) const;

    double beta() const { return beta_; }
    std::size_t node_count() const { return nodes_.size(); }

private:
    struct Triangle {
        Vec3 a, b, c;
    };
    struct Node {
        Vec3 center = Vec3::Zero();      ///< area-weighted centroid of the node's triangles
        double radius = 0;               ///< farthest triangle vertex from center
        Vec3 dipole = Vec3::Zero();      ///< sum of area * unit normal
        Eigen::Matrix3d first = Eigen::Matrix3d::Zero();  ///< sum of n_i * integral (x - center)_j dA
        /// sum of n_i * integral (x - center)_j (x - center)_k dA, as [i](j, k)
        Eigen::Matrix3d second[3] = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
        std::uint32_t begin = 0, end = 0;  ///< triangle range (leaves)
        std::int32_t left = -1, right = -1;
    };

    std::int32_t build(std::uint32_t begin, std::uint32_t end, std::vector<Vec3>& centroids);
    void fill_moments(Node& node) const;
    double far_field(const Node& node, const Vec3& q) const;

    std::vector<Triangle> triangles_;
    std::vector<Node> nodes_;
    double beta_;
};

}  // namespace uos
