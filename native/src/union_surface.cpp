#include "uos/union_surface.h"

#include <optional>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

#include "uos/error.h"

namespace uos {

/// A hierarchy of uniform grids: a sphere of radius r sits in the level whose cells are
/// at least 2r wide, in the (at most 8) cells its bounding box meets; a query visits one
/// cell per level.
struct UnionIndex::Impl {
    const SphereSet& spheres;
    Vec3 origin;
    double base = 1.0;  // cell size of level 0
    int levels = 0;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> entries;  // (level + cell key, sphere), sorted

    explicit Impl(const SphereSet& s) : spheres(s) {}

    static std::uint64_t key(int level, std::int64_t i, std::int64_t j, std::int64_t k) {
        const std::uint64_t m = (1u << 19) - 1;
        return (std::uint64_t(level) << 57) | (std::uint64_t(i) & m) | ((std::uint64_t(j) & m) << 19) |
               ((std::uint64_t(k) & m) << 38);
    }
    std::int64_t coord(double x, int axis, int level) const {
        return static_cast<std::int64_t>(std::floor((x - origin[axis]) / std::ldexp(base, level)));
    }
    template <typename F>
    void for_each_candidate(const Vec3& p, F&& f) const {
        for (int level = 0; level < levels; ++level) {
            const auto k = key(level, coord(p.x(), 0, level), coord(p.y(), 1, level), coord(p.z(), 2, level));
            auto it = std::lower_bound(entries.begin(), entries.end(), std::make_pair(k, std::uint32_t(0)));
            for (; it != entries.end() && it->first == k; ++it)
                if (!f(Eigen::Index(it->second))) return;
        }
    }
};

UnionIndex::UnionIndex(const SphereSet& spheres) : impl_(std::make_unique<Impl>(spheres)) {
    const auto n = spheres.size();
    if (n == 0) return;
    auto& I = *impl_;
    const double rmax = spheres.radii.maxCoeff();
    const double extent = (spheres.centers.colwise().maxCoeff() - spheres.centers.colwise().minCoeff()).maxCoeff();
    // Level 0 no finer than 2^-20 of the largest radius or of the extent (zero radii allowed).
    I.base = std::max({2.0 * spheres.radii.minCoeff(), 2.0 * rmax * std::ldexp(1.0, -20),
                       extent * std::ldexp(1.0, -18), 1e-12});
    I.origin = spheres.centers.colwise().minCoeff().transpose() - Vec3::Constant(rmax);
    I.entries.reserve(n * 4);
    for (std::size_t s = 0; s < n; ++s) {
        const Vec3 c = spheres.centers.row(Eigen::Index(s)).transpose();
        const double rs = spheres.radii[Eigen::Index(s)];
        const int level = std::max(0, int(std::ceil(std::log2(std::max(2.0 * rs / I.base, 1.0)))));
        I.levels = std::max(I.levels, level + 1);
        for (std::int64_t i = I.coord(c.x() - rs, 0, level); i <= I.coord(c.x() + rs, 0, level); ++i)
            for (std::int64_t j = I.coord(c.y() - rs, 1, level); j <= I.coord(c.y() + rs, 1, level); ++j)
                for (std::int64_t k = I.coord(c.z() - rs, 2, level); k <= I.coord(c.z() + rs, 2, level); ++k)
                    I.entries.emplace_back(Impl::key(level, i, j, k), std::uint32_t(s));
    }
    tbb::parallel_sort(I.entries.begin(), I.entries.end());
}

UnionIndex::~UnionIndex() = default;
UnionIndex::UnionIndex(UnionIndex&&) noexcept = default;

double UnionIndex::depth(const Vec3& p) const {
    const auto& I = *impl_;
    double best = -std::numeric_limits<double>::infinity();
    I.for_each_candidate(p, [&](Eigen::Index s) {
        best = std::max(best, I.spheres.radii[s] - (p - I.spheres.centers.row(s).transpose()).norm());
        return true;
    });
    return best;
}

bool UnionIndex::inside(const Vec3& p, double eps, std::size_t skip) const {
    const auto& I = *impl_;
    bool found = false;
    I.for_each_candidate(p, [&](Eigen::Index s) {
        if (std::size_t(s) == skip) return true;
        const double r = I.spheres.radii[s] - eps;
        if (r > 0 && (p - I.spheres.centers.row(s).transpose()).squaredNorm() < r * r) found = true;
        return !found;
    });
    return found;
}

namespace {

/// For small sets, the spheres meeting each sphere (brute force over pairs): testing a
/// point of sphere s against them is cheaper than the index. Empty for large sets.
std::vector<std::vector<std::uint32_t>> small_set_neighbours(const SphereSet& spheres) {
    const std::size_t n = spheres.size();
    std::vector<std::vector<std::uint32_t>> out;
    if (n > 5000) return out;
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            const double rr = spheres.radii[Eigen::Index(i)] + spheres.radii[Eigen::Index(j)];
            if ((spheres.centers.row(Eigen::Index(i)) - spheres.centers.row(Eigen::Index(j))).squaredNorm() < rr * rr) {
                out[i].push_back(std::uint32_t(j));
                out[j].push_back(std::uint32_t(i));
            }
        }
    return out;
}

/// Whether q lies deeper than eps inside one of @p candidates, skipping @p skip.
bool inside_some(const SphereSet& spheres, const std::vector<std::uint32_t>& candidates, const Vec3& q, double eps,
                 std::size_t skip) {
    for (std::uint32_t j : candidates) {
        if (j == skip) continue;
        const double r = spheres.radii[Eigen::Index(j)] - eps;
        if (r > 0 && (q - spheres.centers.row(Eigen::Index(j)).transpose()).squaredNorm() < r * r) return true;
    }
    return false;
}

}  // namespace

std::vector<Vec3> sample_union_surface(const SphereSet& spheres, double spacing, std::vector<std::uint32_t>* owners) {
    if (!(spacing > 0)) throw Error("union surface sampling: spacing must be positive");
    double area = 0;
    for (Eigen::Index s = 0; s < spheres.radii.size(); ++s) area += 4 * M_PI * spheres.radii[s] * spheres.radii[s];
    if (area / (spacing * spacing) > 2e9)
        throw Error("union surface sampling: spacing " + std::to_string(spacing) + " would need over 2e9 samples");
    const auto neighbours = small_set_neighbours(spheres);
    std::optional<UnionIndex> index;
    if (neighbours.empty()) index.emplace(spheres);
    const std::size_t n = spheres.size();
    std::vector<std::vector<Vec3>> per_sphere(n);
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const auto& range) {
        for (std::size_t s = range.begin(); s != range.end(); ++s) {
            const Vec3 c = spheres.centers.row(Eigen::Index(s)).transpose();
            const double r = spheres.radii[Eigen::Index(s)];
            const double eps = 1e-9 * std::max(1.0, r);
            const auto m = std::max<std::size_t>(
                12, static_cast<std::size_t>(std::ceil(4 * M_PI * r * r / (spacing * spacing))));
            for (std::size_t i = 0; i < m; ++i) {
                const double z = 1.0 - (2.0 * double(i) + 1.0) / double(m);
                const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
                const double phi = golden * double(i);
                const Vec3 q = c + r * Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
                const bool covered = index ? index->inside(q, eps, s) : inside_some(spheres, neighbours[s], q, eps, s);
                if (!covered) per_sphere[s].push_back(q);
            }
        }
    });
    std::vector<Vec3> out;
    if (owners) owners->clear();
    for (std::size_t s = 0; s < n; ++s) {
        out.insert(out.end(), per_sphere[s].begin(), per_sphere[s].end());
        if (owners) owners->insert(owners->end(), per_sphere[s].size(), std::uint32_t(s));
    }
    return out;
}

std::vector<Vec3> sample_union_creases(const SphereSet& spheres, double spacing,
                                       std::vector<std::array<std::uint32_t, 2>>* owners) {
    if (!(spacing > 0)) throw Error("union crease sampling: spacing must be positive");
    const auto neighbours = small_set_neighbours(spheres);
    std::optional<UnionIndex> index;
    if (neighbours.empty()) index.emplace(spheres);
    const std::size_t n = spheres.size();
    std::vector<std::vector<Vec3>> points(n);
    std::vector<std::vector<std::uint32_t>> partner(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16), [&](const auto& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            const Vec3 ci = spheres.centers.row(Eigen::Index(i)).transpose();
            const double ri = spheres.radii[Eigen::Index(i)];
            for (std::size_t j = i + 1; j < n; ++j) {
                const Vec3 cj = spheres.centers.row(Eigen::Index(j)).transpose();
                const double rj = spheres.radii[Eigen::Index(j)];
                const Vec3 axis = cj - ci;
                const double d = axis.norm();
                if (!(d < ri + rj) || d <= std::abs(ri - rj)) continue;  // apart, or one inside the other
                const Vec3 u = axis / d;
                const double x = (d * d + ri * ri - rj * rj) / (2 * d);  // circle plane, from ci along u
                const double rc = std::sqrt(std::max(0.0, ri * ri - x * x));
                const Vec3 centre = ci + x * u;
                const Vec3 a = (std::abs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(u).normalized();
                const Vec3 b = u.cross(a);
                const auto m = std::max<std::size_t>(8, std::size_t(std::ceil(2 * M_PI * rc / spacing)));
                const double eps = 1e-9 * std::max(1.0, std::max(ri, rj));
                for (std::size_t k = 0; k < m; ++k) {
                    const double t = 2 * M_PI * (double(k) + 0.5) / double(m);
                    const Vec3 q = centre + rc * (std::cos(t) * a + std::sin(t) * b);
                    const bool covered = index ? index->inside(q, eps)
                                                            : inside_some(spheres, neighbours[i], q, eps, std::size_t(-1));
                    if (!covered) {
                        points[i].push_back(q);
                        partner[i].push_back(std::uint32_t(j));
                    }
                }
            }
        }
    });
    std::vector<Vec3> out;
    if (owners) owners->clear();
    for (std::size_t i = 0; i < n; ++i) {
        out.insert(out.end(), points[i].begin(), points[i].end());
        if (owners)
            for (std::uint32_t j : partner[i]) owners->push_back({std::uint32_t(i), j});
    }
    return out;
}

}  // namespace uos
