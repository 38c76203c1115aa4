// Shared helpers of the C++ tests: CGAL's sample meshes and analytic solids on grids.
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "uos/convert/convert.h"
#include "uos/convert/fit_spheres.h"
#include "uos/io/mesh_io.h"
#include "uos/core/volume_grid.h"

namespace uos::test {

/// The build tree's test-data folder (BUILD/test-data beside BUILD/bin/uos_tests). Found at
/// run time, not compiled in: an absolute path in the flags would make every test's ccache
/// entry differ from one clone to the next.
inline std::filesystem::path test_data_dir() {
    return std::filesystem::canonical("/proc/self/exe").parent_path().parent_path() / "test-data";
}

/// @p n spheres with centres on the line through the origin along (1, 2, 3), at uniform
/// random places in [0, 10) along it, radii uniform in [0.1, 0.3).
inline SphereSet collinear_spheres(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Vec3> c;
    std::vector<double> r;
    const Vec3 d = Vec3(1, 2, 3).normalized();
    for (int i = 0; i < n; ++i) {
        c.push_back(10 * u(rng) * d);
        r.push_back(0.1 + 0.2 * u(rng));
    }
    return make_sphere_set(c, r);
}

/// Path of a mesh from Debian's libcgal-demo data (extracted once into the build tree).
/// Fails the test (never skips) when the package is missing.
inline std::string cgal_mesh(const std::string& name) {
    namespace fs = std::filesystem;
    const fs::path dir = test_data_dir();
    const fs::path file = dir / "data" / "meshes" / name;
    if (!fs::exists(file)) {
        if (!fs::exists(UOS_CGAL_DATA_TARBALL)) {
            ADD_FAILURE() << UOS_CGAL_DATA_TARBALL << " is missing: install libcgal-demo";
            return file.string();
        }
        fs::create_directories(dir);
        const std::string cmd = "tar -xzf " + std::string(UOS_CGAL_DATA_TARBALL) + " -C " + dir.string() +
                                " data/meshes/" + name;
        EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    }
    return file.string();
}

/// CGAL's hand, read once.
inline const TriangleMesh& hand_mesh() {
    static const TriangleMesh m = read_mesh(cgal_mesh("hand.off"));
    return m;
}

/// The hand's dense spheres at resolution 48 (28k spheres), converted once.
inline const SphereSet& dense_hand() {
    static const SphereSet s = [] {
        ConvertOptions o;
        o.resolution = 48;
        return convert_mesh(hand_mesh(), o).spheres;
    }();
    return s;
}

/// The hand's bounding-box diagonal.
inline double hand_diagonal() {
    Vec3 lo, hi;
    mesh_bounds(hand_mesh(), lo, hi);
    return (hi - lo).norm();
}

/// @p mesh's spheres: converted at @p resolution and fitted to exactly @p count.
inline SphereSet fitted_spheres(const TriangleMesh& mesh, int resolution, std::size_t count) {
    ConvertOptions co;
    co.resolution = resolution;
    const SphereSet dense = convert_mesh(mesh, co).spheres;
    FitOptions fo;
    fo.count = count;
    fo.measure = false;
    return fit_spheres(mesh, dense, fo).spheres;
}

/// Signed volume enclosed by a closed triangle mesh (positive when oriented outward).
inline double signed_volume(const TriangleMesh& m) {
    double v = 0.0;
    for (const auto& t : m.triangles)
        v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
    return v;
}

/// Largest | |v - c| - r | over the mesh's vertices: how far a mesh of a sphere is off it.
inline double worst_off_sphere(const TriangleMesh& m, const Vec3& c, double r) {
    double worst = 0.0;
    for (const Vec3& v : m.vertices) worst = std::max(worst, std::abs((v - c).norm() - r));
    return worst;
}

/// @p mesh with every vertex mapped by x -> linear x + offset.
inline TriangleMesh transformed_mesh(const TriangleMesh& mesh, const Eigen::Matrix3d& linear, const Vec3& offset) {
    TriangleMesh m = mesh;
    for (auto& v : m.vertices) v = linear * v + offset;
    return m;
}

/// A signed distance function sampled on a dense grid around it, as a level set.
struct AnalyticSolid {
    std::string name;
    std::function<double(double, double, double)> sdf;  ///< < 0 inside
    double extent;                                      ///< |x|,|y|,|z| <= extent covers it
};

/// gtest prints the solid by name.
inline void PrintTo(const AnalyticSolid& s, std::ostream* os) { *os << s.name; }

inline std::vector<AnalyticSolid> analytic_solids() {
    return {
        {"sphere", [](double x, double y, double z) { return std::sqrt(x * x + y * y + z * z) - 1.0; }, 1.0},
        {"torus",
         [](double x, double y, double z) {
             const double q = std::sqrt(x * x + y * y) - 0.7;
             return std::sqrt(q * q + z * z) - 0.3;
         },
         1.0},
        {"box",
         [](double x, double y, double z) {
             const double qx = std::abs(x) - 0.8, qy = std::abs(y) - 0.5, qz = std::abs(z) - 0.6;
             const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0), oz = std::max(qz, 0.0);
             return std::sqrt(ox * ox + oy * oy + oz * oz) + std::min(std::max(qx, std::max(qy, qz)), 0.0);
         },
         0.8},
        {"rounded_box",
         [](double x, double y, double z) {
             const double qx = std::abs(x) - 0.65, qy = std::abs(y) - 0.35, qz = std::abs(z) - 0.45;
             const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0), oz = std::max(qz, 0.0);
             return std::sqrt(ox * ox + oy * oy + oz * oz) + std::min(std::max(qx, std::max(qy, qz)), 0.0) - 0.15;
         },
         0.8},
        {"capsule",
         [](double x, double y, double z) {
             const double h = std::clamp(z, -0.6, 0.6);
             return std::sqrt(x * x + y * y + (z - h) * (z - h)) - 0.35;
         },
         0.95},
    };
}

/// Dense level set of @p solid with voxel size @p v; voxel (0,0,0) at the lower corner.
struct DenseSolid {
    std::vector<float> values;
    int n = 0;
    double voxel = 0;
    double origin[3] = {0, 0, 0};
    openvdb::FloatGrid::Ptr grid;
    Vec3 position(int i, int j, int k) const {
        return Vec3(origin[0] + i * voxel, origin[1] + j * voxel, origin[2] + k * voxel);
    }
    float value(int i, int j, int k) const { return values[(std::size_t(i) * n + j) * n + k]; }
};

inline DenseSolid dense_solid(const AnalyticSolid& solid, double voxel) {
    DenseSolid d;
    d.voxel = voxel;
    d.n = static_cast<int>(std::ceil(2 * (solid.extent + 3 * voxel) / voxel)) + 1;
    for (double& o : d.origin) o = -(solid.extent + 3 * voxel) + 0.123 * voxel;  // off-lattice
    d.values.resize(std::size_t(d.n) * d.n * d.n);
    for (int i = 0; i < d.n; ++i)
        for (int j = 0; j < d.n; ++j)
            for (int k = 0; k < d.n; ++k) {
                const Vec3 p = d.position(i, j, k);
                d.values[(std::size_t(i) * d.n + j) * d.n + k] = float(solid.sdf(p.x(), p.y(), p.z()));
            }
    d.grid = grid_from_dense(d.values.data(), d.n, d.n, d.n, voxel, d.origin, 1e30f);
    d.grid->setGridClass(openvdb::GRID_LEVEL_SET);
    return d;
}

}  // namespace uos::test

#include <tbb/parallel_for.h>

#include <atomic>

#include "uos/core/sphere_set.h"
#include "uos/surface/union_surface.h"

namespace uos::test {

/// Checks that the two-sided Hausdorff distance between the union's surface and the zero
/// set of @p sdf (< 0 inside, 1-Lipschitz) is at most @p eps, on a lattice of spacing @p w
/// over [lo, hi]:
///  - every lattice point with sdf > eps is outside the union, every one with sdf < -eps
///    inside (so every union-surface point has |sdf| <= eps, up to the lattice spacing);
///  - every true-surface point p (projected from the lattice) has a union-surface point
///    within eps: the segment from p to p -/+ eps n (n the outward normal) leaves / enters
///    the union.
/// Returns the number of violations (and reports the first few).
/// @p project, when given, puts a point near the surface onto it directly (the closest
/// surface point q and the outward unit normal there; false when it cannot), instead of
/// Newton steps along the sdf's finite-difference gradient (costly for a mesh's sdf).
using SurfaceProjection = std::function<bool(const Vec3& p, Vec3& q, Vec3& normal)>;
inline std::size_t hausdorff_violations(const SphereSet& spheres, const std::function<double(const Vec3&)>& sdf,
                                        double eps, double w, const Vec3& lo, const Vec3& hi,
                                        bool report = true, const SurfaceProjection& project = {}) {
    const UnionIndex index(spheres);
    std::atomic<std::size_t> bad{0}, surface{0}, shell{0};
    const double h = 1e-6;
    auto gradient = [&](const Vec3& p) {
        const double f = sdf(p);
        return Vec3((sdf(p + Vec3(h, 0, 0)) - f) / h, (sdf(p + Vec3(0, h, 0)) - f) / h,
                    (sdf(p + Vec3(0, 0, h)) - f) / h);
    };
    // Blocks of B^3 lattice points far from the surface (sdf is 1-Lipschitz) are skipped.
    const int B = 8;
    const double reach = eps + 4 * w + std::sqrt(3.0) * B * w / 2 + w;
    const Eigen::Vector3i n = ((hi - lo) / w).array().ceil().cast<int>() + 1;
    tbb::parallel_for(0, (n.x() + B - 1) / B, [&](int block) {
        const int bi = block * B;
        for (int bj = 0; bj < n.y(); bj += B)
            for (int bk = 0; bk < n.z(); bk += B) {
                const Vec3 centre = lo + w * Vec3(bi + B / 2.0 - 0.5, bj + B / 2.0 - 0.5, bk + B / 2.0 - 0.5);
                if (std::abs(sdf(centre)) > reach) continue;
                for (int i = bi; i < std::min(bi + B, n.x()); ++i)
                    for (int j = bj; j < std::min(bj + B, n.y()); ++j)
                        for (int k = bk; k < std::min(bk + B, n.z()); ++k) {
                Vec3 p = lo + w * Vec3(i, j, k);
                const double f = sdf(p);
                if (std::abs(f) >= eps + 4 * w) {  // checks nothing; nor can the next few (1-Lipschitz)
                    k += int(std::floor((std::abs(f) - eps - 4 * w) / w));
                    continue;
                }
                if (f > eps && f < eps + 4 * w) {
                    ++shell;
                    if (index.inside(p) && ++bad <= 5 && report)
                        ADD_FAILURE() << "union reaches a point " << f << " outside the surface at " << p.transpose();
                } else if (f < -eps && f > -eps - 4 * w) {
                    ++shell;
                    if (!index.inside(p) && ++bad <= 5 && report)
                        ADD_FAILURE() << "union misses a point " << -f << " inside the surface at " << p.transpose();
                }
                if (std::abs(f) < w) {  // project onto the surface
                    Vec3 n;
                    if (project) {
                        Vec3 q;
                        if (!project(p, q, n)) continue;
                        p = q;
                    } else {
                        for (int it = 0; it < 10 && std::abs(sdf(p)) > 1e-9; ++it) {
                            const Vec3 g = gradient(p);
                            p -= sdf(p) * g / std::max(g.squaredNorm(), 1e-12);
                        }
                        if (std::abs(sdf(p)) > 1e-7) continue;
                        n = gradient(p).normalized();
                    }
                    ++surface;
                    const bool in = index.inside(p);
                    const bool crosses = in ? !index.inside(p + eps * n) : index.inside(p - eps * n);
                    if (!crosses && ++bad <= 5 && report)
                        ADD_FAILURE() << "true surface point " << p.transpose() << " is over " << eps
                                      << " from the union surface";
                }
                        }
            }
    });
    EXPECT_GT(surface.load(), 100u) << "too few surface samples: the check would be vacuous";
    EXPECT_GT(shell.load(), 100u) << "too few shell samples: the check would be vacuous";
    return bad.load();
}

}  // namespace uos::test
