// Bench: matching two sphere models with features (thesis 6.3): preparation (power
// diagram features, exact moments, enclosing sphere) and the certified optimal matching.
// Usage: uos_bench_match MESH_A MESH_B RESOLUTION COUNT [COUNT...] [--second-resolution R]
// Each mesh is converted at RESOLUTION (B at R when given) and fitted to COUNT spheres
// (outside the timing).
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "uos/convert/convert.h"
#include "uos/convert/fit_spheres.h"
#include "uos/io/mesh_io.h"
#include "uos/match/sphere_matching.h"

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
std::string base_name(const std::string& path) { return path.substr(path.rfind('/') + 1); }
}  // namespace

int main(int argc, char** argv) {
    if (argc < 5) {
        std::fprintf(stderr, "usage: %s MESH_A MESH_B RESOLUTION COUNT [COUNT...]\n", argv[0]);
        return 2;
    }
    try {
        const auto mesh_a = uos::read_mesh(argv[1]);
        const auto mesh_b = uos::read_mesh(argv[2]);
        std::vector<std::size_t> counts;
        int second = std::stoi(argv[3]);
        for (int k = 4; k < argc; ++k) {
            if (std::string(argv[k]) == "--second-resolution" && k + 1 < argc) second = std::stoi(argv[++k]);
            else counts.push_back(std::stoul(argv[k]));
        }
        uos::ConvertOptions co;
        co.resolution = std::stoi(argv[3]);
        const auto dense_a = uos::convert_mesh(mesh_a, co).spheres;
        co.resolution = second;
        const auto dense_b = uos::convert_mesh(mesh_b, co).spheres;
        for (const std::size_t count : counts) {
            uos::FitOptions fo;
            fo.count = count;
            fo.measure = false;
            const auto a = uos::fit_spheres(mesh_a, dense_a, fo).spheres;
            const auto b = uos::fit_spheres(mesh_b, dense_b, fo).spheres;
            const auto t0 = std::chrono::steady_clock::now();
            const auto ma = uos::prepare_match_model(a);
            const auto mb = uos::prepare_match_model(b);
            const double t_prepare = seconds_since(t0);
            const auto t1 = std::chrono::steady_clock::now();
            const auto m = uos::match_models(ma, mb);
            const double t_match = seconds_since(t1);
            rusage ru{};
            getrusage(RUSAGE_SELF, &ru);
            std::printf("%-12s x %-12s (res %s / %d) %5zu x %5zu | prepare %.3f s  match %.3f s  total %.3f s | distance %.4f | peak %.0f MB\n",
                        base_name(argv[1]).c_str(), base_name(argv[2]).c_str(), argv[3], second, a.size(), b.size(), t_prepare,
                        t_match, t_prepare + t_match, m.shape_distance, ru.ru_maxrss / 1024.0);
            std::fflush(stdout);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
