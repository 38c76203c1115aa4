// Mesh route (mesh -> narrow-band level set -> volume route) and mesh-vertex route on
// CGAL's real meshes: Theorem 3 against the mesh, bad meshes, determinism.
#include <gtest/gtest.h>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "test_support.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/io/mesh_io.h"
#include "uos/core/mesh_topology.h"

namespace uos {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_face_graph_triangle_primitive<Mesh>>>;

/// Signed distance to a closed mesh: CGAL AABB-tree distance, signed by the angle-weighted
/// pseudonormal of the closest feature (Baerentzen and Aanaes 2005: exact for a closed
/// manifold mesh, and a dot product instead of a ray cast), with CGAL's Side_of_triangle_mesh
/// where that dot product is too close to zero to trust.
class MeshSdf {
public:
    explicit MeshSdf(const TriangleMesh& m) {
        std::vector<Mesh::Vertex_index> vs;
        for (const auto& v : m.vertices) vs.push_back(mesh_.add_vertex(Point(v.x(), v.y(), v.z())));
        for (const auto& t : m.triangles) mesh_.add_face(vs[t[0]], vs[t[1]], vs[t[2]]);
        tree_ = std::make_unique<Tree>(faces(mesh_).first, faces(mesh_).second, mesh_);
        tree_->accelerate_distance_queries();
        side_ = std::make_unique<CGAL::Side_of_triangle_mesh<Mesh, K>>(mesh_);
        face_normal_.assign(mesh_.number_of_faces(), Vec3::Zero());
        vertex_normal_.assign(mesh_.number_of_vertices(), Vec3::Zero());
        for (const auto f : faces(mesh_)) {
            const auto h = mesh_.halfedge(f);
            const Mesh::Vertex_index c[3] = {mesh_.target(h), mesh_.target(mesh_.next(h)),
                                             mesh_.target(mesh_.next(mesh_.next(h)))};
            const Vec3 n = (at(c[1]) - at(c[0])).cross(at(c[2]) - at(c[0])).normalized();
            face_normal_[f.idx()] = n;
            for (int i = 0; i < 3; ++i) {  // each corner's angle weights the face at that vertex
                const Vec3 e1 = (at(c[(i + 1) % 3]) - at(c[i])).normalized();
                const Vec3 e2 = (at(c[(i + 2) % 3]) - at(c[i])).normalized();
                vertex_normal_[c[i].idx()] += std::acos(std::clamp(e1.dot(e2), -1.0, 1.0)) * n;
            }
        }
    }
    /// Points farther than @p far from the surface get +distance without the sign.
    double operator()(const Vec3& v, double far = std::numeric_limits<double>::infinity()) const {
        Vec3 q;
        Mesh::Face_index f;
        const double d = closest(v, q, f);
        if (d > far) return d;
        return inside(v, q, f) ? -d : d;
    }
    /// The closest mesh point to @p v and the outward normal there, (v - q) / |v - q| signed
    /// by the side v is on (false when v lies on the mesh: no direction).
    bool project(const Vec3& v, Vec3& q, Vec3& normal) const {
        Mesh::Face_index f;
        const double d = closest(v, q, f);
        if (!(d > 1e-9)) return false;
        normal = (v - q) / d * (inside(v, q, f) ? -1.0 : 1.0);
        return true;
    }
    /// CGAL's ray-cast sign alone, for checking the pseudonormal sign.
    bool inside_by_ray(const Vec3& v) const {
        return (*side_)(Point(v.x(), v.y(), v.z())) == CGAL::ON_BOUNDED_SIDE;
    }

private:
    Vec3 at(Mesh::Vertex_index v) const {
        const Point& p = mesh_.point(v);
        return Vec3(p.x(), p.y(), p.z());
    }
    double closest(const Vec3& v, Vec3& q, Mesh::Face_index& f) const {
        const auto [c, face] = tree_->closest_point_and_primitive(Point(v.x(), v.y(), v.z()));
        q = Vec3(c.x(), c.y(), c.z());
        f = face;
        return (v - q).norm();
    }
    /// The pseudonormal of the feature of face @p f that holds @p q: the face's normal inside
    /// it, the sum of the two faces' normals on an edge, the angle-weighted sum at a vertex.
    /// Points near an edge or corner count as on it, which keeps the sign right for them.
    bool inside(const Vec3& v, const Vec3& q, Mesh::Face_index f) const {
        const auto h0 = mesh_.halfedge(f);
        const Mesh::Halfedge_index h[3] = {h0, mesh_.next(h0), mesh_.next(mesh_.next(h0))};
        // Corner i is the target of h[i]; the edge opposite corner i is h[(i + 2) % 3].
        const Vec3 a = at(mesh_.target(h[0])), b = at(mesh_.target(h[1])), c = at(mesh_.target(h[2]));
        const Vec3 n = (b - a).cross(c - a);
        const double area2 = n.squaredNorm();
        const double l[3] = {(b - q).cross(c - q).dot(n) / area2, (c - q).cross(a - q).dot(n) / area2,
                             (a - q).cross(b - q).dot(n) / area2};
        const double tol = 1e-7;
        int zeros = 0, last_zero = -1, one = 0;
        for (int i = 0; i < 3; ++i) {
            if (l[i] < tol) ++zeros, last_zero = i;
            else one = i;
        }
        Vec3 pseudo = face_normal_[f.idx()];
        if (zeros == 1) {
            const auto e = h[(last_zero + 2) % 3];
            const auto other = mesh_.face(mesh_.opposite(e));
            if (other != Mesh::null_face()) pseudo += face_normal_[other.idx()];
        } else if (zeros >= 2) {
            pseudo = vertex_normal_[mesh_.target(h[one]).idx()];
        }
        const double dot = (v - q).dot(pseudo);
        if (std::abs(dot) > 1e-6 * (v - q).norm() * pseudo.norm()) return dot < 0;
        return inside_by_ray(v);
    }

    Mesh mesh_;
    std::unique_ptr<Tree> tree_;
    std::unique_ptr<CGAL::Side_of_triangle_mesh<Mesh, K>> side_;
    std::vector<Vec3> face_normal_, vertex_normal_;
};

// The oracle below signs distances by pseudonormals; near the surface, where that matters,
// it must agree with CGAL's ray casting.
TEST(MeshRoute, PseudonormalSignAgreesWithRayCasting) {
    for (const char* name : {"bunny00.off", "knot1.off", "hand.off"}) {
        const auto mesh = read_mesh(test::cgal_mesh(name));
        const MeshSdf sdf(mesh);
        Vec3 lo, hi;
        mesh_bounds(mesh, lo, hi);
        const double scale = (hi - lo).norm();
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(0, 1), offset(-0.01, 0.01);
        std::size_t disagree = 0, inside = 0;
        const int n = 3000;
        for (int i = 0; i < n; ++i) {  // points within 1% of the diagonal of a vertex
            const Vec3 p = mesh.vertices[std::size_t(u(rng) * mesh.vertices.size()) % mesh.vertices.size()] +
                           scale * Vec3(offset(rng), offset(rng), offset(rng));
            const bool by_ray = sdf.inside_by_ray(p);
            inside += by_ray;
            disagree += (sdf(p) < 0) != by_ray;
        }
        EXPECT_EQ(disagree, 0u) << name;
        EXPECT_GT(inside, n / 5u) << name;
        EXPECT_LT(inside, 4u * n / 5u) << name;
    }
}

TEST(MeshRoute, BunnyTheorem3AndCounts) {
    const auto mesh = read_mesh(test::cgal_mesh("bunny00.off"));
    ConvertOptions o;
    o.resolution = 128;
    const auto r = convert_mesh(mesh, o);
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    EXPECT_NEAR(r.voxel_size, (hi - lo).maxCoeff() / 128, 1e-12);
    EXPECT_GT(r.boundary_point_count, 3000u);
    EXPECT_GT(r.spheres.size(), 2 * r.boundary_point_count);
    EXPECT_TRUE(r.warnings.empty());
    const MeshSdf sdf(mesh);
    const double v = r.voxel_size;
    // Theorem 3 bounds the error against the sampled solid; the level set itself is within
    // a small fraction of a voxel of the mesh, so the bound is checked against the mesh.
    // It needs an r-regular solid: at 80 voxels the bunny's ear tips are too thin for it
    // (one surface point fails), at 128 they are not.
    const double bound = std::sqrt(3.0) * v, w = v / 2;
    EXPECT_EQ(test::hausdorff_violations(
                  r.spheres, [&](const Vec3& p) { return sdf(p, bound + 5 * w); }, bound, w,
                  lo - Vec3::Constant(2 * v), hi + Vec3::Constant(2 * v), true,
                  [&](const Vec3& p, Vec3& q, Vec3& n) { return sdf.project(p, q, n); }),
              0u);
}

TEST(MeshRoute, FlippedFacesGiveTheSameSolid) {
    auto mesh = read_mesh(test::cgal_mesh("knot1.off"));
    ConvertOptions o;
    o.resolution = 40;
    const auto a = convert_mesh(mesh, o);
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
    const auto b = convert_mesh(mesh, o);
    ASSERT_EQ(a.spheres.size(), b.spheres.size());
    EXPECT_TRUE((a.spheres.radii.array() == b.spheres.radii.array()).all());
}

TEST(MeshRoute, SeveralPartsAllBecomeSpheres) {
    auto one = read_mesh(test::cgal_mesh("knot1.off"));
    Vec3 lo, hi;
    mesh_bounds(one, lo, hi);
    const double shift = 1.5 * (hi - lo).x();
    TriangleMesh two = one;
    const auto n = std::uint32_t(one.vertices.size());
    for (const auto& v : one.vertices) two.vertices.push_back(v + Vec3(shift, 0, 0));
    for (const auto& t : one.triangles) two.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
    EXPECT_EQ(mesh_topology(two).components, 2u);
    ConvertOptions o;
    o.voxel_size = (hi - lo).maxCoeff() / 40;
    const auto a = convert_mesh(one, o);
    const auto b = convert_mesh(two, o);
    std::size_t left = 0, right = 0;
    for (Eigen::Index s = 0; s < b.spheres.centers.rows(); ++s)
        (b.spheres.centers(s, 0) < hi.x() + 0.25 * shift ? left : right) += 1;
    // Each copy gets about the spheres of the lone knot (the grid offset differs slightly).
    EXPECT_NEAR(double(left), double(a.spheres.size()), 0.05 * a.spheres.size());
    EXPECT_NEAR(double(right), double(a.spheres.size()), 0.05 * a.spheres.size());
}

TEST(MeshRoute, OpenMeshGivesASolidOrAClearError) {
    for (const char* name : {"cube-ouvert.off", "holes.off", "elephant-with-holes.off"}) {
        const auto mesh = read_mesh(test::cgal_mesh(name));
        EXPECT_FALSE(mesh_topology(mesh).closed) << name;
        ConvertOptions o;
        o.resolution = 32;
        try {
            const auto r = convert_mesh(mesh, o);
            EXPECT_GT(r.spheres.size(), 0u) << name;
            ASSERT_FALSE(r.warnings.empty()) << name << ": an open mesh must come with a warning";
            EXPECT_NE(r.warnings.front().find("not closed"), std::string::npos) << r.warnings.front();
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("encloses no volume"), std::string::npos) << name << ": " << e.what();
            EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << name << ": " << e.what();
        }
    }
}

TEST(MeshRoute, BadMeshesAreClearErrors) {
    TriangleMesh empty;
    EXPECT_THROW(convert_mesh(empty, ConvertOptions{}), Error);
    auto mesh = read_mesh(test::cgal_mesh("knot1.off"));
    auto nan = mesh;
    nan.vertices[7].y() = std::nan("");
    try {
        convert_mesh(nan, ConvertOptions{});
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("vertex 7"), std::string::npos) << e.what();
    }
    ConvertOptions huge;
    huge.resolution = 100000;
    try {
        convert_mesh(mesh, huge);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("memory limit"), std::string::npos) << e.what();
    }
    TriangleMesh flat;
    flat.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
    flat.triangles = {{0, 1, 2}};
    EXPECT_THROW(convert_mesh(flat, ConvertOptions{}), Error);
    // A voxel over half the longest side (as --resolution below 2), on every mesh route.
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const double longest = (hi - lo).maxCoeff();
    for (int route = 0; route < 2; ++route) {
        ConvertOptions coarse;
        const auto convert = [&] { return route == 0 ? convert_mesh(mesh, coarse) : convert_mesh_winding(mesh, coarse); };
        coarse.voxel_size = 0.51 * longest;
        try {
            convert();
            ADD_FAILURE() << "route " << route << ": a voxel over half the mesh was accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("is over half the mesh's longest side"), std::string::npos) << e.what();
        }
        coarse.voxel_size = 1e30;
        EXPECT_THROW(convert(), Error);
        coarse.voxel_size = 0.49 * longest;  // two voxels along the longest side: converted
        EXPECT_NO_THROW(convert()) << route;
    }
}

TEST(MeshRoute, DeterministicOnARealMesh) {
    const auto mesh = read_mesh(test::cgal_mesh("hand.off"));
    ConvertOptions o;
    o.resolution = 64;
    const auto a = convert_mesh(mesh, o);
    const auto b = convert_mesh(mesh, o);
    ASSERT_EQ(a.spheres.size(), b.spheres.size());
    EXPECT_TRUE((a.spheres.centers.array() == b.spheres.centers.array()).all());
    EXPECT_TRUE((a.spheres.radii.array() == b.spheres.radii.array()).all());
}

TEST(MeshVertexRoute, FourDotProductTestKeepsInsideSpheres) {
    const auto mesh = read_mesh(test::cgal_mesh("bunny00.off"));
    const auto r = convert_mesh_vertices(mesh, ConvertOptions{});
    EXPECT_EQ(r.boundary_point_count, mesh.vertices.size());
    EXPECT_GT(r.spheres.size(), mesh.vertices.size());
    const MeshSdf sdf(mesh);
    // Sphere centres lie inside the mesh (the local test may keep a few spheres whose
    // centre pokes out in concave places; the thesis verifies those by ray casting).
    std::size_t outside = 0;
    for (Eigen::Index s = 0; s < r.spheres.centers.rows(); ++s)
        if (sdf(r.spheres.centers.row(s).transpose()) > 0) ++outside;
    EXPECT_LT(double(outside), 0.01 * r.spheres.size()) << outside << " of " << r.spheres.size();
    // Flipping every face must not matter: CGAL orients the closed mesh outward.
    auto flipped = mesh;
    for (auto& t : flipped.triangles) std::swap(t[1], t[2]);
    const auto f = convert_mesh_vertices(flipped, ConvertOptions{});
    EXPECT_EQ(f.spheres.size(), r.spheres.size());
}

}  // namespace
}  // namespace uos
