#include "uos/convert/internal/classify_by_normals.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace uos {

std::vector<std::uint8_t> classify_by_normals(const std::vector<DelaunaySphere>& spheres,
                                              const std::vector<Vec3>& points,
                                              const std::vector<Vec3>& directions) {
    std::vector<std::uint8_t> inside(spheres.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, spheres.size(), 4096), [&](const auto& range) {
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
            const auto& s = spheres[k];
            if (!std::isfinite(s.radius)) continue;
            bool all = true;
            for (auto v : s.vertices)
                if (!((points[v] - s.center).dot(directions[v]) > 0.0)) { all = false; break; }
            inside[k] = all ? 1 : 0;
        }
    });
    return inside;
}

}  // namespace uos
