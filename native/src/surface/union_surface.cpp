#include "uos/surface/union_surface.h"

#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits.h>

#include <optional>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

#include "uos/core/error.h"

namespace uos {

namespace {

/// A hierarchy of uniform grids: a sphere of radius r sits in the level whose cells are
/// at least 2r wide, in the (at most 8) cells its bounding box meets; a query visits one
/// cell per level, found in a hash table.
struct SphereGrid {
    const SphereSet& spheres;
    Vec3 origin;
    double base = 1.0;  // cell size of level 0
    int levels = 0;
    std::vector<double> cell;  // cell size of each level: ldexp(base, level)
    std::vector<std::uint32_t> ids;  // sphere indices, by cell key, then radius (descending), then index
    struct Ball {
        double x, y, z, r;
    };
    std::vector<Ball> balls;  // the spheres of ids, copied so that a cell's spheres are contiguous
    /// Open addressing: each non-empty cell's key and its range of ids.
    struct Slot {
        std::uint64_t key = kEmpty;
        std::uint32_t begin = 0, end = 0;
    };
    static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
    std::vector<Slot> table;
    int shift = 64;

    static std::uint64_t key(int level, std::int64_t i, std::int64_t j, std::int64_t k) {
        const std::uint64_t m = (1u << 19) - 1;
        return (std::uint64_t(level) << 57) | (std::uint64_t(i) & m) | ((std::uint64_t(j) & m) << 19) |
               ((std::uint64_t(k) & m) << 38);
    }
    std::int64_t coord(double x, int axis, int level) const {
        return static_cast<std::int64_t>(std::floor((x - origin[axis]) / cell[std::size_t(level)]));
    }
    std::size_t home(std::uint64_t k) const {
        return std::size_t((k * 0x9E3779B97F4A7C15ull) >> shift);
    }

    explicit SphereGrid(const SphereSet& s) : spheres(s) {
        const auto n = spheres.size();
        if (n == 0) return;
        const double rmax = spheres.radii.maxCoeff();
        const double extent =
            (spheres.centers.colwise().maxCoeff() - spheres.centers.colwise().minCoeff()).maxCoeff();
        // Level 0 no finer than 2^-20 of the largest radius or of the extent (zero radii allowed).
        base = std::max({2.0 * spheres.radii.minCoeff(), 2.0 * rmax * std::ldexp(1.0, -20),
                         extent * std::ldexp(1.0, -18), 1e-12});
        origin = spheres.centers.colwise().minCoeff().transpose() - Vec3::Constant(rmax);
        std::vector<int> level_of(n);
        for (std::size_t s = 0; s < n; ++s) {
            const double rs = spheres.radii[Eigen::Index(s)];
            level_of[s] = std::max(0, int(std::ceil(std::log2(std::max(2.0 * rs / base, 1.0)))));
            levels = std::max(levels, level_of[s] + 1);
        }
        for (int l = 0; l < levels; ++l) cell.push_back(std::ldexp(base, l));
        std::vector<std::pair<std::uint64_t, std::uint32_t>> entries;  // (level + cell key, sphere)
        entries.reserve(n * 4);
        for (std::size_t s = 0; s < n; ++s) {
            const Vec3 c = spheres.centers.row(Eigen::Index(s)).transpose();
            const double rs = spheres.radii[Eigen::Index(s)];
            const int level = level_of[s];
            for (std::int64_t i = coord(c.x() - rs, 0, level); i <= coord(c.x() + rs, 0, level); ++i)
                for (std::int64_t j = coord(c.y() - rs, 1, level); j <= coord(c.y() + rs, 1, level); ++j)
                    for (std::int64_t k = coord(c.z() - rs, 2, level); k <= coord(c.z() + rs, 2, level); ++k)
                        entries.emplace_back(key(level, i, j, k), std::uint32_t(s));
        }
        // In a cell, the larger spheres first: they are the likelier to hold a point.
        tbb::parallel_sort(entries.begin(), entries.end(), [&](const auto& a, const auto& b) {
            if (a.first != b.first) return a.first < b.first;
            const double ra = spheres.radii[Eigen::Index(a.second)], rb = spheres.radii[Eigen::Index(b.second)];
            return ra != rb ? ra > rb : a.second < b.second;
        });
        ids.resize(entries.size());
        balls.resize(entries.size());
        std::size_t cells = 0;
        for (std::size_t e = 0; e < entries.size(); ++e) {
            ids[e] = entries[e].second;
            const Eigen::Index s = Eigen::Index(ids[e]);
            balls[e] = Ball{spheres.centers(s, 0), spheres.centers(s, 1), spheres.centers(s, 2), spheres.radii[s]};
            cells += e == 0 || entries[e].first != entries[e - 1].first;
        }
        std::size_t size = 16;
        shift = 60;
        while (size < 2 * cells) size *= 2, --shift;
        table.assign(size, Slot{});
        for (std::size_t e = 0; e < entries.size();) {
            std::size_t f = e;
            while (f < entries.size() && entries[f].first == entries[e].first) ++f;
            std::size_t h = home(entries[e].first);
            while (table[h].key != kEmpty) h = (h + 1) & (size - 1);
            table[h] = Slot{entries[e].first, std::uint32_t(e), std::uint32_t(f)};
            e = f;
        }
    }

    /// Calls f(entry) for the entries (ids[entry], balls[entry]) of the cells holding @p p,
    /// one cell per level, until f returns false.
    template <typename F>
    void for_each_candidate(const Vec3& p, F&& f) const {
        const std::size_t mask = table.size() - 1;
        for (int level = 0; level < levels; ++level) {
            const auto k = key(level, coord(p.x(), 0, level), coord(p.y(), 1, level), coord(p.z(), 2, level));
            for (std::size_t h = home(k);; h = (h + 1) & mask) {
                const Slot& slot = table[h];
                if (slot.key == k) {
                    for (std::uint32_t e = slot.begin; e != slot.end; ++e)
                        if (!f(e)) return;
                    break;
                }
                if (slot.key == kEmpty) break;
            }
        }
    }

    /// A sphere other than @p skip holding @p p deeper than @p eps, or -1.
    std::int64_t holder(const Vec3& p, double eps, std::size_t skip) const {
        std::int64_t found = -1;
        if (table.empty()) return found;
        for_each_candidate(p, [&](std::uint32_t e) {
            const Ball& b = balls[e];
            const double r = b.r - eps;
            if (r > 0 && (p - Vec3(b.x, b.y, b.z)).squaredNorm() < r * r && ids[e] != skip) found = ids[e];
            return found < 0;
        });
        return found;
    }

    /// max over the candidates of r - |p - c|.
    double depth(const Vec3& p) const {
        double best = -std::numeric_limits<double>::infinity();
        if (table.empty()) return best;
        for_each_candidate(p, [&](std::uint32_t e) {
            const Ball& b = balls[e];
            best = std::max(best, b.r - (p - Vec3(b.x, b.y, b.z)).norm());
            return true;
        });
        return best;
    }
};

/// A sphere (c, r) lifted to the 4D point (c, sqrt(R^2 - r^2)), R the largest radius: the
/// squared 4D distance from (p, 0) is the power |p - c|^2 - r^2 plus R^2, so p is inside the
/// sphere iff the lifted point is within R of (p, 0). A Kd-tree answers that for all spheres
/// at once, pruning by radius as well as position, where the grid scans every sphere that
/// reaches p's cells: thousands just outside a dense union of large overlapping spheres,
/// such as the thesis's (every one of them touches the surface). About 5x faster there.
struct Lifted {
    double x[4];  // c, then sqrt(R^2 - r^2)
    double r;
};
struct LiftedCoordinates {
    using result_type = const double*;
    const double* operator()(const Lifted& p) const { return p.x; }
    const double* operator()(const Lifted& p, int) const { return p.x + 4; }
};
using LiftedTraits = CGAL::Search_traits<double, Lifted, const double*, LiftedCoordinates, CGAL::Dimension_tag<4>>;
using LiftedTree = CGAL::Kd_tree<LiftedTraits>;
using LiftedBall = CGAL::Fuzzy_sphere<LiftedTraits>;

}  // namespace

struct UnionIndex::Impl : SphereGrid {
    explicit Impl(const SphereSet& s) : SphereGrid(s) {
        if (s.size() < 64) return;  // the grid's few candidates are cheaper than a search
        R = s.radii.maxCoeff();
        std::vector<Lifted> lifted(s.size());
        for (std::size_t i = 0; i < s.size(); ++i) {
            const auto e = Eigen::Index(i);
            lifted[i] = Lifted{{s.centers(e, 0), s.centers(e, 1), s.centers(e, 2),
                                std::sqrt(std::max(R * R - s.radii[e] * s.radii[e], 0.0))},
                               s.radii[e]};
        }
        tree = std::make_unique<LiftedTree>(lifted.begin(), lifted.end());
        tree->build();  // now, so that concurrent queries only read it
    }

    bool inside(const Vec3& p, double eps, std::size_t skip) const {
        if (!tree || eps != 0.0 || skip != std::size_t(-1)) return holder(p, eps, skip) >= 0;
        const auto found = tree->search_any_point(LiftedBall(Lifted{{p.x(), p.y(), p.z(), 0.0}, 0.0}, R));
        if (!found) return false;
        const Vec3 c(found->x[0], found->x[1], found->x[2]);
        if ((p - c).squaredNorm() < found->r * found->r) return true;
        return holder(p, eps, skip) >= 0;  // a rounded tie at the boundary: the grid is exact
    }

    double R = 0;
    std::unique_ptr<LiftedTree> tree;
};

UnionIndex::UnionIndex(const SphereSet& spheres) : impl_(std::make_unique<Impl>(spheres)) {}

UnionIndex::~UnionIndex() = default;
UnionIndex::UnionIndex(UnionIndex&&) noexcept = default;

double UnionIndex::depth(const Vec3& p) const { return impl_->depth(p); }

bool UnionIndex::inside(const Vec3& p, double eps, std::size_t skip) const {
    return impl_->inside(p, eps, skip);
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

/// One of @p candidates other than @p skip holding q deeper than eps, or -1.
std::int64_t holder_among(const SphereSet& spheres, const std::vector<std::uint32_t>& candidates, const Vec3& q,
                          double eps, std::size_t skip) {
    for (std::uint32_t j : candidates) {
        if (j == skip) continue;
        const double r = spheres.radii[Eigen::Index(j)] - eps;
        if (r > 0 && (q - spheres.centers.row(Eigen::Index(j)).transpose()).squaredNorm() < r * r) return j;
    }
    return -1;
}

bool inside_some(const SphereSet& spheres, const std::vector<std::uint32_t>& candidates, const Vec3& q, double eps,
                 std::size_t skip) {
    return holder_among(spheres, candidates, q, eps, skip) >= 0;
}

}  // namespace

std::vector<Vec3> sample_union_surface(const SphereSet& input, double spacing, std::vector<std::uint32_t>* owners) {
    if (!(spacing > 0)) throw Error("union surface sampling: spacing must be positive");
    // Identical or nearly identical spheres (within 1e-6 of the spacing of a larger one) are
    // sampled once: copies would each keep all their points (no copy holds another's points
    // strictly inside) and each lookup would scan all of them.
    std::vector<std::uint32_t> kept;
    const SphereSet spheres = merge_within(input, 1e-6 * spacing, &kept);
    double area = 0;
    for (Eigen::Index s = 0; s < spheres.radii.size(); ++s) area += 4 * M_PI * spheres.radii[s] * spheres.radii[s];
    if (area / (spacing * spacing) > 2e9)
        throw Error("union surface sampling: spacing " + std::to_string(spacing) + " would need over 2e9 samples");
    const auto neighbours = small_set_neighbours(spheres);
    std::optional<SphereGrid> grid;
    if (neighbours.empty()) grid.emplace(spheres);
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
            // The spheres that held this sphere's latest points, most recent first, are tried
            // before the lookup: in a dense set a few of them hold most of its points. A point
            // none of them holds is looked up, so the result is the lookup's.
            constexpr int kRecent = 16;
            std::int64_t recent[kRecent];
            std::fill(recent, recent + kRecent, -1);
            for (std::size_t i = 0; i < m; ++i) {
                const double z = 1.0 - (2.0 * double(i) + 1.0) / double(m);
                const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
                const double phi = golden * double(i);
                const Vec3 q = c + r * Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
                int hit = -1;
                for (int t = 0; t < kRecent && recent[t] >= 0; ++t) {
                    const double rj = spheres.radii[Eigen::Index(recent[t])] - eps;
                    if (rj > 0 && (q - spheres.centers.row(Eigen::Index(recent[t])).transpose()).squaredNorm() < rj * rj) {
                        hit = t;
                        break;
                    }
                }
                std::int64_t holder = hit >= 0 ? recent[hit] : -1;
                if (hit < 0) {
                    holder = grid ? grid->holder(q, eps, s) : holder_among(spheres, neighbours[s], q, eps, s);
                    hit = kRecent - 1;
                }
                if (holder < 0) {
                    per_sphere[s].push_back(q);
                    continue;
                }
                for (int t = hit; t > 0; --t) recent[t] = recent[t - 1];
                recent[0] = holder;
            }
        }
    });
    std::vector<Vec3> out;
    if (owners) owners->clear();
    for (std::size_t s = 0; s < n; ++s) {
        out.insert(out.end(), per_sphere[s].begin(), per_sphere[s].end());
        if (owners) owners->insert(owners->end(), per_sphere[s].size(), kept[s]);
    }
    return out;
}

std::vector<Vec3> sample_union_creases(const SphereSet& spheres, double spacing,
                                       std::vector<std::array<std::uint32_t, 2>>* owners) {
    if (!(spacing > 0)) throw Error("union crease sampling: spacing must be positive");
    const auto neighbours = small_set_neighbours(spheres);
    std::optional<SphereGrid> grid;
    if (neighbours.empty()) grid.emplace(spheres);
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
                    const bool covered = grid ? grid->holder(q, eps, std::size_t(-1)) >= 0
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
