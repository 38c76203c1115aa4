// Sphere features (thesis 6.3.3 (a)-(d)) and the spring-energy feature distance.
//
// For a fixed pairing of arms, sum |R u_i - v_i|^2 over the pairs of real arms is
// sum(|u|^2 + |v|^2) - 2 tr(R H) with H = sum u_i v_i^T, and max over rotations of tr(R H)
// is s1 + s2 + sign(det H) s3 with s1 >= s2 >= s3 the singular values of H (Kabsch): in
// closed form for two pairs, else the largest root of Horn's quartic by Newton from above
// (see max_trace). Pairings are tried in order of their rotation-free lower bound
// sum (|u_i| - |v_i|)^2 and stop once that bound reaches the best energy; a pairing stops
// as soon as its descending upper bound of tr(R H) shows it cannot beat the best.
// A pair with a missing arm (no neighbour) turns freely and adds (|u| - |v|)^2.
#include "uos/match/sphere_features.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "uos/core/error.h"
#include "uos/match/internal/power_neighbours.h"

namespace uos {
namespace {

/// The 24 permutations of 4 arms.
struct Permutations {
    std::array<std::array<int, kFeatureArms>, 24> p{};
    Permutations() {
        std::array<int, kFeatureArms> a{0, 1, 2, 3};
        int k = 0;
        do p[std::size_t(k++)] = a;
        while (std::next_permutation(a.begin(), a.end()));
    }
};
const Permutations kPermutations;

/// Eigenvalues of a symmetric positive semi-definite 3x3 matrix, descending (closed form).
std::array<double, 3> symmetric_eigenvalues(const Eigen::Matrix3d& m) {
    const double p1 = m(0, 1) * m(0, 1) + m(0, 2) * m(0, 2) + m(1, 2) * m(1, 2);
    const double q = m.trace() / 3.0;
    if (p1 <= 1e-300) {
        std::array<double, 3> e{m(0, 0), m(1, 1), m(2, 2)};
        std::sort(e.begin(), e.end(), std::greater<double>());
        return e;
    }
    const double a = m(0, 0) - q, b = m(1, 1) - q, c = m(2, 2) - q;
    const double p = std::sqrt((a * a + b * b + c * c + 2.0 * p1) / 6.0);
    const Eigen::Matrix3d bm = (m - q * Eigen::Matrix3d::Identity()) / p;
    const double r = std::clamp(bm.determinant() / 2.0, -1.0, 1.0);
    const double phi = std::acos(r) / 3.0;
    const double e1 = q + 2.0 * p * std::cos(phi);
    const double e3 = q + 2.0 * p * std::cos(phi + 2.0943951023931953);
    return {e1, 3.0 * q - e1 - e3, e3};
}

/// The exact Kabsch value s1 + s2 + sign(det H) s3 (singular values s1 >= s2 >= s3).
double kabsch_value(const Eigen::Matrix3d& h, const Eigen::Matrix3d& m, double t, double s) {
    const double det = h.determinant();
    if (!(s > 1e-6 * t * t)) {
        // Nearly parallel arms (s2 below 1e-3 s1): Jacobi's SVD of H keeps the small values
        // that anything built on H^T H would lose.
        const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(h).singularValues();
        return sv[0] + sv[1] + (det < 0 ? -sv[2] : sv[2]);
    }
    const auto e = symmetric_eigenvalues(m);
    const double s1 = std::sqrt(std::max(e[0], 0.0)), s2 = std::sqrt(std::max(e[1], 0.0));
    const double s3 = std::min(s2, std::abs(det) / (s1 * s2));  // from det: precise when small
    double p = s1 + s2 + (det < 0 ? -s3 : s3);
    for (int it = 0; it < 2; ++it) {  // polish on the quartic below
        const double q = p * p - t;
        const double df = 4.0 * p * q - 8.0 * det;
        if (!(df > 0.0)) break;
        p -= (q * q - 8.0 * det * p - 4.0 * s) / df;
    }
    return p;
}

/// max over rotations R of tr(R H) for H the sum of @p pairs outer products u v^T: the
/// Kabsch value s1 + s2 + sign(det H) s3 of H's singular values. One pair: |u||v|; two
/// (rank 2): s1 + s2 = sqrt(T + 2 s1 s2) with T = |H|_F^2 and s1 s2 = @p cross2 =
/// |u1 x u2| |v1 x v2| (stable where the arms are nearly parallel). More: it is the largest
/// root of Horn's quartic f(p) = (p^2 - T)^2 - 8 det(H) p - 4 S (S the second invariant of
/// H^T H), reached by Newton's method from the upper bound min(@p upper, sqrt(3 T)): from
/// above the largest root of a polynomial with only real roots Newton descends onto it, so
/// every iterate is an upper bound and the loop stops as soon as the energy it implies
/// reaches @p give_up (the caller's best so far). Where rounding breaks the descent (a
/// double root) the exact closed form takes over.
double max_trace(const Eigen::Matrix3d& h, int pairs, double upper, double cross2, double fixed, double give_up) {
    if (pairs <= 0) return 0.0;
    if (pairs == 1) return upper;
    const Eigen::Matrix3d m = h.transpose() * h;
    const double t = m.trace();
    double p = std::min(upper, std::sqrt(3.0 * std::max(t, 0.0)));
    if (fixed - 2.0 * p >= give_up) return p;
    if (pairs == 2) return std::sqrt(std::max(0.0, t + 2.0 * cross2));
    const double s = std::max(0.0, 0.5 * (t * t - m.squaredNorm()));
    if (!(s > 1e-6 * t * t)) return kabsch_value(h, m, t, s);
    const double det = h.determinant();
    for (int it = 0; it < 40; ++it) {
        const double q = p * p - t;
        const double f = q * q - 8.0 * det * p - 4.0 * s;
        const double df = 4.0 * p * q - 8.0 * det;
        if (!(f > 0.0) || !(df > 0.0)) break;  // at the root, or rounding: settle exactly
        const double next = p - f / df;
        if (!(next < p)) break;
        if (p - next <= 1e-15 * p) return next;
        p = next;
        if (fixed - 2.0 * p >= give_up) return p;  // cannot beat the best: stop early
    }
    return kabsch_value(h, m, t, s);
}

/// The rotation maximising tr(R H); near-ties broken towards @p prior.
Eigen::Matrix3d best_rotation(const Eigen::Matrix3d& h, const Eigen::Matrix3d& prior) {
    // tr(R (H + eps P^T)) = tr(R H) + eps tr(R P^T): among (near-)maximisers of tr(R H)
    // this picks the one closest to P, and P itself when H = 0.
    const Eigen::Matrix3d hr = h + 1e-9 * (1.0 + h.norm()) * prior.transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(hr, Eigen::ComputeFullU | Eigen::ComputeFullV);
    // tr(R U S V^T) is maximal for R = V D U^T, D = diag(1, 1, det(V U^T)).
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) d(2, 2) = -1.0;
    return svd.matrixV() * d * svd.matrixU().transpose();
}

}  // namespace

double missing_arm_length() { return 1.0 + std::sin(std::atan(-1.0)); }

std::vector<SphereFeature> sphere_features(const SphereSet& spheres) {
    validate_spheres(spheres, "features");
    const auto neighbours = local_power_neighbours(spheres, kFeatureReach);
    const std::size_t n = spheres.size();
    std::vector<SphereFeature> out(n);
    const double missing = missing_arm_length();
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 c = spheres.centers.row(Eigen::Index(i)).transpose();
        const double r = spheres.radii[Eigen::Index(i)];
        std::vector<std::uint32_t> list = neighbours[i];
        // Of coincident centres there is no direction: skip them.
        list.erase(std::remove_if(list.begin(), list.end(), [&](std::uint32_t j) {
                       return (spheres.centers.row(Eigen::Index(j)).transpose() - c).squaredNorm() == 0.0;
                   }),
                   list.end());
        // Largest first; of equal radii the nearest (the order of the input must not
        // matter: equal spheres are common), then by index.
        auto dist2 = [&](std::uint32_t j) { return (spheres.centers.row(Eigen::Index(j)).transpose() - c).squaredNorm(); };
        std::sort(list.begin(), list.end(), [&](std::uint32_t a, std::uint32_t b) {
            const double ra = spheres.radii[Eigen::Index(a)], rb = spheres.radii[Eigen::Index(b)];
            if (ra != rb) return ra > rb;
            const double da = dist2(a), db = dist2(b);
            return da != db ? da < db : a < b;
        });
        SphereFeature& f = out[i];
        f.present = int(std::min<std::size_t>(list.size(), kFeatureArms));
        for (int k = 0; k < kFeatureArms; ++k) {
            if (k < f.present) {
                const std::uint32_t j = list[std::size_t(k)];
                const Vec3 d = spheres.centers.row(Eigen::Index(j)).transpose() - c;
                const double dist = d.norm();
                const double g = (spheres.radii[Eigen::Index(j)] - r) / dist;
                const double m = 1.0 + g / std::hypot(1.0, g);  // 1 + sin(arctan g), no overflow
                f.arm[std::size_t(k)] = (m / dist) * d;
                f.length[std::size_t(k)] = m;
            } else {
                f.arm[std::size_t(k)] = Eigen::Vector3d::Zero();
                f.length[std::size_t(k)] = missing;
            }
        }
    }
    return out;
}

double feature_distance_bound(const SphereFeature& a, const SphereFeature& b) {
    std::array<double, kFeatureArms> la = a.length, lb = b.length;
    std::sort(la.begin(), la.end());
    std::sort(lb.begin(), lb.end());
    double s = 0.0;
    for (int k = 0; k < kFeatureArms; ++k) s += (la[std::size_t(k)] - lb[std::size_t(k)]) * (la[std::size_t(k)] - lb[std::size_t(k)]);
    return s;
}

namespace {

/// Minimum energy over pairings when below @p give_up (and the H of the best pairing),
/// else a value >= give_up.
double min_energy(const SphereFeature& a, const SphereFeature& b, double give_up, Eigen::Matrix3d* best_h) {
    // Per arm pair k, l: the free-pair energy (and rotation-free bound) (|u| - |v|)^2, and
    // for real pairs |u|^2 + |v|^2, |u||v| and u v^T; a pairing sums four of them.
    // The outer products are made when a pairing first needs them.
    std::array<std::array<double, kFeatureArms>, kFeatureArms> gap{};
    for (int k = 0; k < kFeatureArms; ++k)
        for (int l = 0; l < kFeatureArms; ++l) {
            const double d = a.length[std::size_t(k)] - b.length[std::size_t(l)];
            gap[std::size_t(k)][std::size_t(l)] = d * d;
        }
    std::array<std::array<Eigen::Matrix3d, kFeatureArms>, kFeatureArms> outer;
    std::uint32_t made = 0;
    auto outer_of = [&](int k, int l) -> const Eigen::Matrix3d& {
        Eigen::Matrix3d& o = outer[std::size_t(k)][std::size_t(l)];
        if (!(made & (1u << (4 * k + l)))) {
            o.noalias() = a.arm[std::size_t(k)] * b.arm[std::size_t(l)].transpose();
            made |= 1u << (4 * k + l);
        }
        return o;
    };
    // Pairings are evaluated lowest bound first (picked by a linear scan: usually only a
    // few are ever evaluated).
    std::array<double, 24> bound{};
    for (int t = 0; t < 24; ++t) {
        const auto& p = kPermutations.p[std::size_t(t)];
        bound[std::size_t(t)] = gap[0][std::size_t(p[0])] + gap[1][std::size_t(p[1])] + gap[2][std::size_t(p[2])] +
                                gap[3][std::size_t(p[3])];
    }
    double best = give_up;
    if (best_h) best_h->setZero();
    std::uint32_t used = 0;
    for (int round = 0; round < 24; ++round) {
        int pick = -1;
        for (int t = 0; t < 24; ++t)
            if (!(used & (1u << t)) && (pick < 0 || bound[std::size_t(t)] < bound[std::size_t(pick)])) pick = t;
        if (bound[std::size_t(pick)] >= best) break;
        used |= 1u << pick;
        const auto& p = kPermutations.p[std::size_t(pick)];
        Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
        double fixed = 0.0;  // sum |u|^2 + |v|^2 over real pairs, (|u| - |v|)^2 over free ones
        double upper = 0.0;  // sum |u||v| over real pairs >= max tr(R H)
        int pairs = 0;
        std::array<int, 2> first{0, 0}, second{0, 0};  // the first two real pairs
        for (int k = 0; k < kFeatureArms; ++k) {
            const std::size_t l = std::size_t(p[std::size_t(k)]);
            if (k < a.present && int(l) < b.present) {
                const double lu = a.length[std::size_t(k)], lv = b.length[l];
                h += outer_of(k, int(l));
                fixed += lu * lu + lv * lv;
                upper += lu * lv;
                if (pairs < 2) (pairs == 0 ? first : second) = {k, int(l)};
                ++pairs;
            } else {
                fixed += gap[std::size_t(k)][l];
            }
        }
        const double cross2 =
            pairs == 2 ? a.arm[std::size_t(first[0])].cross(a.arm[std::size_t(second[0])]).norm() *
                             b.arm[std::size_t(first[1])].cross(b.arm[std::size_t(second[1])]).norm()
                       : 0.0;
        const double energy =
            std::max(fixed - 2.0 * max_trace(h, pairs, upper, cross2, fixed, best), bound[std::size_t(pick)]);
        if (energy < best) {
            best = energy;
            if (best_h) *best_h = h;
        }
    }
    return best;
}

}  // namespace

double feature_distance(const SphereFeature& a, const SphereFeature& b, Eigen::Matrix3d* rotation,
                        const Eigen::Matrix3d* prior) {
    Eigen::Matrix3d h;
    const double d = min_energy(a, b, std::numeric_limits<double>::infinity(), &h);
    if (rotation) *rotation = best_rotation(h, prior ? *prior : Eigen::Matrix3d::Identity());
    return d;
}

double feature_distance_below(const SphereFeature& a, const SphereFeature& b, double give_up) {
    return min_energy(a, b, give_up, nullptr);
}

}  // namespace uos
