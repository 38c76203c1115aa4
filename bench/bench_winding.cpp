// Bench of the winding-number route (issue 12): each stage's seconds, counts and peak memory.
// Usage: uos_bench_winding MESH RESOLUTION [ROUTE] [HOLES]
//   ROUTE: winding (default), volume, raycast or auto; or points-winding:N / points-scan:N
//   for N random samples of the surface with their face normals, by the points' winding
//   number or the scan route. HOLES: a fraction of the faces to remove first in connected
//   patches (seeded), e.g. 0.1. One run per process (peak RSS).
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "../tests/cpp/test_sampling.h"
#include "../tests/cpp/test_shapes.h"
#include "uos/convert/conversion_route.h"
#include "uos/io/mesh_io.h"

int main(int argc, char** argv) {
    if (argc < 3 || argc > 5) {
        std::fprintf(stderr, "usage: %s MESH RESOLUTION [winding|volume|raycast|auto] [HOLES]\n", argv[0]);
        return 2;
    }
    try {
        auto mesh = uos::read_mesh(argv[1]);
        const double holes = argc > 4 ? std::stod(argv[4]) : 0.0;
        if (holes > 0) mesh = uos::test::punch_holes(mesh, holes, 11);
        std::string route = argc > 3 ? argv[3] : "winding";
        std::size_t samples = 0;  // points-winding:N, points-scan:N
        if (route.rfind("points-", 0) == 0) {
            const auto colon = route.find(':');
            if (colon == std::string::npos) throw std::runtime_error("points routes take :N samples");
            samples = std::stoul(route.substr(colon + 1));
            route = route.substr(7, colon - 7);
        }
        uos::MeshConversionOptions options;
        options.route = uos::parse_route(route);
        options.convert.resolution = std::stoi(argv[2]);
        uos::RangeScan scan;
        if (samples) {
            scan.points = uos::test::surface_samples(mesh, samples, 17, &scan.directions);
            scan.view.assign(samples, -1);
        }
        const auto t0 = std::chrono::steady_clock::now();
        const auto r = samples ? uos::convert_scan_route(scan, options) : uos::convert_mesh_route(mesh, options);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        rusage ru{};
        getrusage(RUSAGE_SELF, &ru);
        if (samples) std::printf("%zu samples, ", samples);
        std::printf("%-8s %4s %6zu tris%s  %8zu points %8zu spheres", r.route.c_str(), argv[2], mesh.triangles.size(),
                    holes > 0 ? (" (" + std::to_string(int(holes * 100 + 0.5)) + "% removed)").c_str() : "",
                    r.boundary_point_count, r.spheres.size());
        for (const auto& [stage, s] : r.stage_seconds) std::printf(" | %s %.2f", stage.c_str(), s);
        std::printf(" || wall %.2f s  peak %.0f MB\n", wall, ru.ru_maxrss / 1024.0);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
