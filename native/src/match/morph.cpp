// Morphs through a chain of models (thesis 6.4.4): match consecutive models, chain the
// pairs into tracks, give every track a path per segment.
#include "uos/match/morph.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "uos/core/error.h"

namespace uos {

Morph build_morph(const std::vector<SphereSet>& models, const MorphOptions& options, const Progress& progress) {
    if (models.size() < 2) throw Error("morph: needs at least two models (got " + std::to_string(models.size()) + ")");
    std::vector<MatchModel> prepared;
    prepared.reserve(models.size());
    for (std::size_t k = 0; k < models.size(); ++k) {
        try {
            prepared.push_back(prepare_match_model(models[k], options.match.segmentation));
        } catch (const Error& e) {
            throw Error("morph: model " + std::to_string(k) + ": " + e.what());
        }
    }
    const std::size_t segments = models.size() - 1;
    progress.report("morph", 0.0);
    // Tracks as index lists: track[t][k] is the sphere of model k.
    std::vector<std::vector<std::uint32_t>> tracks;
    std::vector<std::vector<Eigen::Quaterniond>> turn;  // per track, per segment so far
    Morph out;
    for (std::size_t s = 0; s < segments; ++s) {
        const SphereMatch m = match_models(prepared[s], prepared[s + 1], options.match);
        out.shape_distance.push_back(m.shape_distance);
        const std::size_t n_from = models[s].size();
        // The pairs leaving each sphere of model s.
        std::vector<std::vector<std::size_t>> leaving(n_from);
        for (std::size_t p = 0; p < m.pairs.size(); ++p) leaving[m.pairs[p][0]].push_back(p);
        std::vector<std::vector<std::uint32_t>> next_tracks;
        std::vector<std::vector<Eigen::Quaterniond>> next_turn;
        if (s == 0) {
            for (std::size_t p = 0; p < m.pairs.size(); ++p) {
                next_tracks.push_back({m.pairs[p][0], m.pairs[p][1]});
                next_turn.push_back({m.rotation[p]});
            }
        } else {
            // The tracks arriving at each sphere of model s, paired round robin with the
            // pairs leaving it (duplicates coincide at model s, so any pairing is exact).
            std::vector<std::vector<std::size_t>> arriving(n_from);
            for (std::size_t t = 0; t < tracks.size(); ++t) arriving[tracks[t].back()].push_back(t);
            for (std::size_t i = 0; i < n_from; ++i) {
                const auto& in = arriving[i];
                const auto& outp = leaving[i];
                if (in.empty() || outp.empty()) throw Error("morph: a sphere lost its partner (internal error)");
                const std::size_t count = std::max(in.size(), outp.size());
                for (std::size_t q = 0; q < count; ++q) {
                    const std::size_t t = in[q % in.size()], p = outp[q % outp.size()];
                    std::vector<std::uint32_t> track = tracks[t];
                    track.push_back(m.pairs[p][1]);
                    std::vector<Eigen::Quaterniond> tt = turn[t];
                    tt.push_back(m.rotation[p]);
                    next_tracks.push_back(std::move(track));
                    next_turn.push_back(std::move(tt));
                }
            }
        }
        tracks = std::move(next_tracks);
        turn = std::move(next_turn);
        progress.report("morph", double(s + 1) / double(segments));
    }
    const std::size_t count = tracks.size();
    out.keys.resize(models.size());
    for (std::size_t k = 0; k < models.size(); ++k) {
        out.keys[k].centers.resize(Eigen::Index(count), 3);
        out.keys[k].radii.resize(Eigen::Index(count));
        for (std::size_t t = 0; t < count; ++t) {
            out.keys[k].centers.row(Eigen::Index(t)) = models[k].centers.row(tracks[t][k]);
            out.keys[k].radii[Eigen::Index(t)] = models[k].radii[tracks[t][k]];
        }
    }
    out.paths.assign(segments, std::vector<MorphPath>(count));
    for (std::size_t s = 0; s < segments; ++s)
        for (std::size_t t = 0; t < count; ++t) {
            const Vec3 from = out.keys[s].centers.row(Eigen::Index(t)).transpose();
            const Vec3 to = out.keys[s + 1].centers.row(Eigen::Index(t)).transpose();
            out.paths[s][t] = options.path == MorphPathKind::Arc ? arc_path(from, to, turn[t][s].toRotationMatrix())
                                                                 : straight_path(from, to);
        }
    return out;
}

SphereSet interpolate_morph(const Morph& morph, double factor) {
    if (morph.keys.size() < 2) throw Error("morph: an empty morph has no in-betweens");
    if (!std::isfinite(factor)) throw Error("morph: the factor must be finite");
    const std::size_t segments = morph.segments();
    const double f = std::clamp(factor, 0.0, 1.0) * double(segments);
    const std::size_t s = std::min<std::size_t>(segments - 1, std::size_t(std::floor(f)));
    const double t = f - double(s);
    if (t == 0.0) return morph.keys[s];
    if (t == 1.0) return morph.keys[s + 1];
    const SphereSet& a = morph.keys[s];
    const SphereSet& b = morph.keys[s + 1];
    SphereSet out;
    out.centers.resize(a.centers.rows(), 3);
    out.radii = (1.0 - t) * a.radii + t * b.radii;
    for (Eigen::Index j = 0; j < a.centers.rows(); ++j)
        out.centers.row(j) = point_on_path(morph.paths[s][std::size_t(j)], a.centers.row(j).transpose(), t).transpose();
    return out;
}

}  // namespace uos
