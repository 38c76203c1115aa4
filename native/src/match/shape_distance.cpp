// Shape distances between models (thesis 6.4.2).
#include "uos/match/shape_distance.h"

#include <tbb/parallel_for.h>

#include <string>

#include "uos/core/error.h"

namespace uos {

double shape_distance(const SphereSet& a, const SphereSet& b, const MatchOptions& options, const Progress& progress) {
    return match_spheres(a, b, options, progress).shape_distance;
}

Eigen::MatrixXd distance_matrix(const std::vector<SphereSet>& models, const MatchOptions& options,
                                const Progress& progress) {
    const std::size_t n = models.size();
    progress.report("distance matrix", 0.0);
    std::vector<MatchModel> prepared(n);
    for (std::size_t i = 0; i < n; ++i) {
        try {
            prepared[i] = prepare_match_model(models[i], options.segmentation);
        } catch (const Error& e) {
            throw Error("model " + std::to_string(i) + ": " + e.what());
        }
    }
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(Eigen::Index(n), Eigen::Index(n));
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) pairs.emplace_back(i, j);
    // A few pairs at a time (each match is itself parallel), reporting in between.
    const std::size_t batch = 2;
    for (std::size_t k0 = 0; k0 < pairs.size(); k0 += batch) {
        const std::size_t k1 = std::min(pairs.size(), k0 + batch);
        tbb::parallel_for(k0, k1, [&](std::size_t k) {
            const auto [i, j] = pairs[k];
            const double x = match_models(prepared[i], prepared[j], options).shape_distance;
            d(Eigen::Index(i), Eigen::Index(j)) = x;
            d(Eigen::Index(j), Eigen::Index(i)) = x;
        });
        if (k1 < pairs.size()) progress.report("distance matrix", double(k1) / double(pairs.size()));
    }
    progress.report("distance matrix", 1.0);
    return d;
}

}  // namespace uos
