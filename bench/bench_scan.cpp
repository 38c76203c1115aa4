// Bench of the ray-cast and scan routes (issue 6): counts, seconds per stage, peak memory and
// the quality (two-sided Hausdorff in ray spacings h, stray spheres beyond 3 h) of one
// conversion, printed as one Markdown table row.
// Usage:
//   uos_bench_scan --header                       the table header
//   uos_bench_scan raycast MESH RESOLUTION VIEWS [--measure UNION_H [MESH_H]]
//   uos_bench_scan scan MESH DIVISIONS VIEWS [--measure UNION_H [MESH_H]]
//       (a simulated range scan from VIEWS scanner positions at spacing = longest side / DIVISIONS)
//   --measure: the quality's sampling spacings of the union and the mesh in h (default 0.5 0.5)
//   --budget N: sample the union coarser when its spheres would need more than N samples
//               (4e6; 0 = never); --no-quality: skip the measurement
// One conversion per process: peak RSS (VmHWM) is monotone over a process.
// The quality measurement runs after the timing and is not part of any timing column.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "test_scans.h"  // the tests' simulated scanner and scanner ring
#include "uos/convert/convert.h"
#include "uos/io/mesh_io.h"
#include "uos/convert/ray_cast_sampling.h"
#include "uos/measure/surface_distance.h"

namespace {

using namespace uos;
using namespace uos::test;


/// The rays ray_cast_mesh casts: per view, the lattice points (with that view's shift) inside
/// the disc of radius (bounding radius + h); the same loop, without the casting.
std::size_t raycast_ray_count(const TriangleMesh& mesh, const RayCastOptions& options) {
    const double h = ray_spacing(mesh, options);
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const double radius = 0.5 * (hi - lo).norm();
    const long long side = static_cast<long long>(std::ceil(2.0 * radius / h)) + 1;
    std::size_t rays = 0;
    for (int k = 0; k < options.views; ++k) {
        const double su = std::fmod(0.5 + 0.7548776662466927 * double(k), 1.0) * h;
        const double sv = std::fmod(0.5 + 0.5698402909980532 * double(k), 1.0) * h;
        for (long long i = 0; i < side; ++i)
            for (long long j = 0; j < side; ++j) {
                const double x = double(i) * h + su - radius, y = double(j) * h + sv - radius;
                if (x * x + y * y <= (radius + h) * (radius + h)) ++rays;
            }
    }
    return rays;
}

/// VmHWM of this process in MB (peak resident set).
double peak_rss_mb() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
    return -1;
}

double stage(const ConvertResult& r, const std::string& name) {
    for (const auto& [s, t] : r.stage_seconds)
        if (s == name) return t;
    return 0;
}

std::string file_name(const std::string& path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc >= 2 && std::strcmp(argv[1], "--header") == 0) {
        std::printf("| model | route | K | rays cast | boundary points | Delaunay spheres | four-dot | "
                    "-sight lines | -view rays | +skin | final spheres | s ray cast | s delaunay | s four-dot | "
                    "s verification | s total | peak RSS MB | Hausdorff/h | union->mesh/h | mesh->union/h | "
                    "spheres > 3h | largest far r/h | measured at |\n");
        std::printf("|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|---|\n");
        return 0;
    }
    if (argc < 5) {
        std::fprintf(stderr,
                     "usage: %s --header | raycast MESH RESOLUTION VIEWS [--measure UNION_H [MESH_H]] | "
                     "scan MESH DIVISIONS VIEWS [--measure UNION_H [MESH_H]]\n",
                     argv[0]);
        return 2;
    }
    try {
        const std::string route = argv[1];
        const TriangleMesh mesh = read_mesh(argv[2]);
        const int n = std::stoi(argv[3]);
        const int views = std::stoi(argv[4]);
        // Sampling spacings of the quality measurement, in h: union and mesh (default 0.5
        // 0.5); the union coarser when it would test more than `budget` samples on the spheres.
        double union_h = 0.5, mesh_h = 0.5, budget = 4e6;
        bool quality = true;
        for (int a = 5; a < argc; ++a) {
            if (std::strcmp(argv[a], "--measure") == 0 && a + 1 < argc) {
                union_h = std::stod(argv[a + 1]);
                mesh_h = a + 2 < argc && argv[a + 2][0] != '-' ? std::stod(argv[a + 2]) : union_h;
            }
            if (std::strcmp(argv[a], "--budget") == 0 && a + 1 < argc) budget = std::stod(argv[a + 1]);
            if (std::strcmp(argv[a], "--no-quality") == 0) quality = false;
        }
        ConvertResult r;
        std::size_t rays = 0;
        double h = 0, t_rays = 0, wall = 0;
        std::string route_label;
        if (route == "raycast") {
            RayCastOptions o;
            o.resolution = n;
            o.views = views;
            rays = raycast_ray_count(mesh, o);  // not timed
            const auto t0 = std::chrono::steady_clock::now();
            r = convert_mesh_raycast(mesh, ConvertOptions{}, o);
            wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            h = r.voxel_size;
            t_rays = stage(r, "ray casting");
            route_label = "raycast " + std::to_string(n);
        } else if (route == "scan") {
            Vec3 lo, hi;
            mesh_bounds(mesh, lo, hi);
            h = (hi - lo).maxCoeff() / n;
            const auto t0 = std::chrono::steady_clock::now();
            const RangeScan scan = simulated_scan(mesh, scanner_ring(mesh, views), h, &rays);
            t_rays = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            r = convert_scan(scan, ConvertOptions{});  // spacing unknown: sight lines
            wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            route_label = "sim. scan side/" + std::to_string(n);
        } else {
            std::fprintf(stderr, "unknown route %s\n", route.c_str());
            return 2;
        }
        const double peak = peak_rss_mb();  // before measuring, so it is the conversion's peak
        // Quality (not timed): the union sampled at union_h x h, the mesh at mesh_h x h, stray
        // spheres beyond 3 h.
        const auto tq = std::chrono::steady_clock::now();
        const double sphere_area = 4.0 * M_PI * r.spheres.radii.squaredNorm();
        if (budget > 0) union_h = std::max(union_h, std::sqrt(sphere_area / budget) / h);
        if (!quality) {
            std::printf("| %s | %s | %d | %zu | %zu | %zu | %zu | %zu | %zu | %zu | %zu | %.2f | %.2f | %.2f | %.2f | "
                        "%.2f | %.0f | - | - | - | - | - | not measured |\n",
                        file_name(argv[2]).c_str(), route_label.c_str(), views, rays, r.boundary_point_count,
                        r.delaunay_sphere_count, r.four_dot_inside, r.verification.removed_by_sight_lines,
                        r.verification.removed_by_view_rays, r.skin_spheres, r.spheres.size(), t_rays,
                        stage(r, "delaunay"), stage(r, "four-dot test"), stage(r, "verification"), wall, peak);
            return 0;
        }
        const SurfaceDistance d = union_mesh_distance(r.spheres, mesh, union_h * h, mesh_h * h, 3.0 * h);
        std::fprintf(stderr, "  (%s %s K=%d: measuring took %.1f s, %.3g sphere samples tested, %zu union samples, %zu mesh samples)\n",
                     file_name(argv[2]).c_str(), route_label.c_str(), views,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - tq).count(),
                     sphere_area / (union_h * h * union_h * h), d.union_samples,
                     d.mesh_samples);
        char measured[64];
        std::snprintf(measured, sizeof measured, "union %.2gh, mesh %.2gh", union_h, mesh_h);
        double largest_far = 0;
        for (auto i : d.far_spheres) largest_far = std::max(largest_far, r.spheres.radii[Eigen::Index(i)]);
        std::printf("| %s | %s | %d | %zu | %zu | %zu | %zu | %zu | %zu | %zu | %zu | %.2f | %.2f | %.2f | %.2f | "
                    "%.2f | %.0f | %.2f | %.2f | %.2f | %zu | %.2f | %s |\n",
                    file_name(argv[2]).c_str(), route_label.c_str(), views, rays, r.boundary_point_count,
                    r.delaunay_sphere_count, r.four_dot_inside, r.verification.removed_by_sight_lines,
                    r.verification.removed_by_view_rays, r.skin_spheres, r.spheres.size(), t_rays,
                    stage(r, "delaunay"), stage(r, "four-dot test"), stage(r, "verification"), wall, peak,
                    d.hausdorff / h, d.union_to_mesh / h, d.mesh_to_union / h, d.far_spheres.size(),
                    largest_far / h, measured);
        std::fflush(stdout);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
