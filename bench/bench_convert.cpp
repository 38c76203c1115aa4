// Bench: time each stage of the mesh route and report peak memory.
// Usage: uos_bench_convert MESH RESOLUTION   (one run per process, so peak RSS is per run)
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "uos/convert/convert.h"
#include "uos/io/mesh_io.h"

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s MESH RESOLUTION\n", argv[0]);
        return 2;
    }
    try {
        const auto t0 = std::chrono::steady_clock::now();
        const auto mesh = uos::read_mesh(argv[1]);
        const double t_read = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        uos::ConvertOptions options;
        options.resolution = std::stoi(argv[2]);
        const auto t1 = std::chrono::steady_clock::now();
        const auto r = uos::convert_mesh(mesh, options);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        rusage ru{};
        getrusage(RUSAGE_SELF, &ru);
        std::printf("%-4s %8zu %9zu  read %.2f", argv[2], r.boundary_point_count, r.spheres.size(), t_read);
        for (const auto& [stage, s] : r.stage_seconds) std::printf("  %s %.2f", stage.c_str(), s);
        // (the mesh checks run concurrently with the level set: they are not added to the wall)
        std::printf("  | convert wall %.2f s  peak %.0f MB  est %.0f MB\n", wall, ru.ru_maxrss / 1024.0,
                    uos::estimate_mesh_route_bytes(mesh, r.voxel_size) / 1e6);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
