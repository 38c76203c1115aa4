// Bench: sphericity clustering (thesis 4.2.2) of the dense model of a mesh, beside thesis
// table 4.6. Usage: uos_bench_cluster MESH RESOLUTION
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "uos/convert/convert.h"
#include "uos/io/mesh_io.h"
#include "uos/simplify/simplify.h"

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s MESH RESOLUTION\n", argv[0]);
        return 2;
    }
    try {
        const auto mesh = uos::read_mesh(argv[1]);
        uos::ConvertOptions options;
        options.resolution = std::stoi(argv[2]);
        const auto dense = uos::convert_mesh(mesh, options).spheres;
        std::printf("%-12s %5s %9zu", std::string(argv[1]).substr(std::string(argv[1]).rfind('/') + 1).c_str(),
                    argv[2], dense.size());
        for (double sigma : {0.97, 0.95, 0.93}) {
            uos::SimplifyOptions so;
            so.mode = uos::SimplifyMode::Sphericity;
            so.value = sigma;
            const auto t0 = std::chrono::steady_clock::now();
            const auto r = uos::simplify_spheres(dense, so);
            const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            std::printf(" | %7zu (%zu clusters, %.2f s)", r.spheres.size(), r.cluster_count, s);
        }
        rusage ru{};
        getrusage(RUSAGE_SELF, &ru);
        std::printf(" | peak %.0f MB\n", ru.ru_maxrss / 1024.0);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
