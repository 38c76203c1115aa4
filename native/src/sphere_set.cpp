#include "uos/sphere_set.h"

#include <algorithm>
#include <numeric>
#include <cmath>
#include <tuple>

#include "uos/error.h"

namespace uos {

void validate_spheres(const SphereSet& s, const std::string& what) {
    if (s.centers.rows() != s.radii.size())
        throw Error(what + ": " + std::to_string(s.centers.rows()) + " centres but " + std::to_string(s.radii.size()) +
                    " radii");
    for (Eigen::Index i = 0; i < s.radii.size(); ++i) {
        if (!s.centers.row(i).allFinite())
            throw Error(what + ": sphere " + std::to_string(i) + " has a NaN or infinite centre");
        if (!(s.radii[i] > 0) || !std::isfinite(s.radii[i]))
            throw Error(what + ": sphere " + std::to_string(i) + " has radius " + std::to_string(s.radii[i]) +
                        "; radii must be positive and finite");
    }
}

SphereSet make_sphere_set(const std::vector<Vec3>& centers, const std::vector<double>& radii) {
    SphereSet s;
    const Eigen::Index n = static_cast<Eigen::Index>(radii.size());
    s.centers.resize(n, 3);
    s.radii.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        s.centers.row(i) = centers[static_cast<std::size_t>(i)].transpose();
        s.radii[i] = radii[static_cast<std::size_t>(i)];
    }
    return s;
}

SphereSet filter_min_radius(const SphereSet& spheres, double min_radius) {
    std::vector<Eigen::Index> keep;
    keep.reserve(spheres.size());
    for (Eigen::Index i = 0; i < spheres.radii.size(); ++i)
        if (spheres.radii[i] >= min_radius) keep.push_back(i);
    SphereSet out;
    out.centers.resize(static_cast<Eigen::Index>(keep.size()), 3);
    out.radii.resize(static_cast<Eigen::Index>(keep.size()));
    for (std::size_t k = 0; k < keep.size(); ++k) {
        out.centers.row(static_cast<Eigen::Index>(k)) = spheres.centers.row(keep[k]);
        out.radii[static_cast<Eigen::Index>(k)] = spheres.radii[keep[k]];
    }
    return out;
}

void sort_canonical(SphereSet& spheres) {
    const Eigen::Index n = spheres.radii.size();
    std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), Eigen::Index(0));
    const auto& c = spheres.centers;
    const auto& r = spheres.radii;
    std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
        return std::make_tuple(c(a, 0), c(a, 1), c(a, 2), r[a]) <
               std::make_tuple(c(b, 0), c(b, 1), c(b, 2), r[b]);
    });
    SphereSet sorted;
    sorted.centers.resize(n, 3);
    sorted.radii.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) {
        sorted.centers.row(k) = c.row(order[static_cast<std::size_t>(k)]);
        sorted.radii[k] = r[order[static_cast<std::size_t>(k)]];
    }
    spheres = std::move(sorted);
}

}  // namespace uos
