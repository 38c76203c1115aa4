// Bench: budget fit (fit_spheres) of a mesh at sphere counts, with the two-sided Hausdorff
// and mean distance (% of the bounding-box diagonal) and the volume IoU.
// Usage: uos_bench_fit MESH RESOLUTION COUNT [COUNT...] [--conservative]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "uos/convert/convert.h"
#include "uos/convert/fit_spheres.h"
#include "uos/io/mesh_io.h"
#include "uos/measure/surface_distance.h"
#include "uos/measure/volume_overlap.h"

int main(int argc, char** argv) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: %s MESH RESOLUTION COUNT [COUNT...] [--conservative]\n", argv[0]);
        return 2;
    }
    try {
        const auto mesh = uos::read_mesh(argv[1]);
        uos::Vec3 lo, hi;
        uos::mesh_bounds(mesh, lo, hi);
        const double diag = (hi - lo).norm();
        uos::ConvertOptions co;
        co.resolution = std::stoi(argv[2]);
        const auto t0 = std::chrono::steady_clock::now();
        const auto dense = uos::convert_mesh(mesh, co).spheres;
        const double t_convert = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        bool conservative = false;
        std::vector<std::size_t> counts;
        for (int a = 3; a < argc; ++a) {
            if (std::strcmp(argv[a], "--conservative") == 0) conservative = true;
            else counts.push_back(std::stoul(argv[a]));
        }
        const std::string name = std::string(argv[1]).substr(std::string(argv[1]).rfind('/') + 1);
        for (std::size_t n : counts) {
            uos::FitOptions fo;
            fo.count = n;
            fo.conservative = conservative;
            fo.measure = false;  // measured below, outside the timing
            const auto t1 = std::chrono::steady_clock::now();
            const auto fit = uos::fit_spheres(mesh, dense, fo);
            const double t_fit = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
            const auto d = uos::union_mesh_distance(fit.spheres, mesh, diag / 1000.0);
            const auto o = uos::union_mesh_overlap(fit.spheres, mesh, 0.0);
            rusage ru{};
            getrusage(RUSAGE_SELF, &ru);
            std::printf("%-10s res %-4s dense %7zu (%.2f s) | N %5zu got %5zu%s | Hausdorff %.2f%% (u->m %.2f%%, m->u %.2f%%) "
                        "mean %.3f%% | IoU %.3f | fit %.2f s, dense+fit %.2f s | peak %.0f MB\n",
                        name.c_str(), argv[2], dense.size(), t_convert, n, fit.spheres.size(),
                        conservative ? " cons" : "", 100 * d.hausdorff / diag, 100 * d.union_to_mesh / diag,
                        100 * d.mesh_to_union / diag, 100 * d.mean / diag, o.iou, t_fit, t_convert + t_fit,
                        ru.ru_maxrss / 1024.0);
            std::fflush(stdout);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
