// Registration from matched spheres (thesis 6.4.1): alternate matching and least squares.
#include "uos/match/registration.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>
#include <string>

#include "uos/core/error.h"

namespace uos {
namespace {

/// Largest move of A's bounding-box corners between transforms @p x and @p y.
double largest_move(const SphereSet& a, const Eigen::Matrix4d& x, const Eigen::Matrix4d& y) {
    const Vec3 lo = a.centers.colwise().minCoeff().transpose(), hi = a.centers.colwise().maxCoeff().transpose();
    double move = 0.0;
    for (int k = 0; k < 8; ++k) {
        const Eigen::Vector4d p((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z(), 1.0);
        move = std::max(move, (x * p - y * p).head<3>().norm());
    }
    return move;
}

}  // namespace

Registration register_spheres(const SphereSet& a, const SphereSet& b, const RegistrationOptions& options,
                              const Progress& progress) {
    if (options.max_iterations < 0) throw Error("register: max_iterations must be >= 0");
    if (!(options.tolerance >= 0)) throw Error("register: tolerance must be >= 0");
    if (!(options.trim > 0 && options.trim <= 1)) throw Error("register: trim must be in (0, 1]");
    auto prepare = [&](const SphereSet& s, const char* name) {
        try {
            return prepare_match_model(s, options.match.segmentation);
        } catch (const Cancelled&) {
            throw;
        } catch (const Error& e) {
            throw Error(std::string("register: ") + name + ": " + e.what());
        }
    };
    const MatchModel ma = prepare(a, "A");
    const MatchModel mb = prepare(b, "B");
    const std::size_t needed = options.kind == TransformKind::Affine ? 4 : 2;
    if (std::min(a.size(), b.size()) < needed)
        throw Error("register: a " + std::string(options.kind == TransformKind::Affine ? "affine" : "rigid or similarity") +
                    " fit needs at least " + std::to_string(needed) + " spheres in each model (A has " +
                    std::to_string(a.size()) + ", B " + std::to_string(b.size()) + ")");
    progress.report("register", 0.0);
    Registration out;
    out.match = match_models(ma, mb, options.match);
    out.transform = out.match.alignment;
    // The closest `trim` of a matching's optimal pairs under transform t (centres and radii).
    struct Pairs {
        PointArray src, dst;
        Eigen::VectorXd rs, rd;
    };
    auto closest = [&](const SphereMatch& m, const Eigen::Matrix4d& t) {
        std::vector<std::pair<double, std::size_t>> by_gap(m.optimal_pairs);
        for (std::size_t k = 0; k < by_gap.size(); ++k) {
            const auto [i, j] = m.pairs[k];
            const Eigen::Vector4d p(a.centers(i, 0), a.centers(i, 1), a.centers(i, 2), 1.0);
            by_gap[k] = {((t * p).head<3>() - b.centers.row(j).transpose()).squaredNorm(), k};
        }
        const std::size_t n = std::min(by_gap.size(), std::max<std::size_t>(4, std::size_t(std::ceil(options.trim * double(by_gap.size())))));
        std::nth_element(by_gap.begin(), by_gap.begin() + std::ptrdiff_t(n) - 1, by_gap.end());
        Pairs out{PointArray(Eigen::Index(n), 3), PointArray(Eigen::Index(n), 3), Eigen::VectorXd(Eigen::Index(n)),
                  Eigen::VectorXd(Eigen::Index(n))};
        for (std::size_t q = 0; q < n; ++q) {
            const auto [i, j] = m.pairs[by_gap[q].second];
            out.src.row(Eigen::Index(q)) = a.centers.row(i);
            out.dst.row(Eigen::Index(q)) = b.centers.row(j);
            out.rs[Eigen::Index(q)] = a.radii[i];
            out.rd[Eigen::Index(q)] = b.radii[j];
        }
        return out;
    };
    const int rounds = options.max_iterations;
    MatchCandidates carry;  // each round's matching starts from the last one's graph and duals
    for (int it = 0; it < rounds; ++it) {
        if (it > 0) out.match = match_models_in_frame(ma, mb, out.transform, options.match, &carry);
        const Pairs p = closest(out.match, out.transform);
        const bool sim = options.kind == TransformKind::Similarity;
        // Where the pairs leave the rotation open (collinear or coincident centres), keep
        // the current one rather than a turn that rounding picks.
        const Eigen::Matrix3d prior = rotation_part(out.transform);
        const Eigen::Matrix4d next = fit_transform(p.src, p.dst, Eigen::VectorXd::Ones(p.src.rows()), options.kind,
                                                   sim ? &p.rs : nullptr, sim ? &p.rd : nullptr, &prior);
        const double move = largest_move(a, next, out.transform);
        out.transform = next;
        out.iterations = it + 1;
        progress.report("register", double(it + 1) / double(rounds));
        if (move <= options.tolerance * mb.diameter) {
            out.converged = true;
            break;
        }
    }
    // The matching that goes with the final transform, and the RMS of its closest pairs.
    out.match = match_models_in_frame(ma, mb, out.transform, options.match, &carry);
    const Pairs p = closest(out.match, out.transform);
    const PointArray moved = (p.src * out.transform.topLeftCorner<3, 3>().transpose()).rowwise() +
                             out.transform.topRightCorner<3, 1>().transpose();
    out.rms = std::sqrt((moved - p.dst).rowwise().squaredNorm().mean());
    progress.report("register", 1.0);
    return out;
}

}  // namespace uos
