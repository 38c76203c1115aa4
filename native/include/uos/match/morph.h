/// @file morph.h
/// @brief Shape interpolation between two or more sphere models (thesis 6.4.4).
#pragma once
#include <vector>

#include <Eigen/Core>

#include "uos/match/internal/morph_path.h"
#include "uos/core/progress.h"
#include "uos/match/sphere_matching.h"

namespace uos {

/// @brief How the centres travel.
enum class MorphPathKind {
    Straight,  ///< straight lines
    Arc,       ///< screw arcs built from each pair's matched rotation
};

/// @brief What to match by and how to move.
struct MorphOptions {
    MatchOptions match;
    MorphPathKind path = MorphPathKind::Straight;
};

/// @brief A morph through key models 0..K-1 (K >= 2) made of tracks: track j is one
/// sphere at every key (keys[k] row j is a sphere of model k, repeated where a sphere has
/// several partners), so the union of keys[k] is exactly model k's union.
struct Morph {
    std::vector<SphereSet> keys;                ///< K sets of T spheres
    std::vector<std::vector<MorphPath>> paths;  ///< K - 1 segments of T paths (keys[s] to keys[s+1])
    std::vector<double> shape_distance;         ///< per segment
    std::size_t tracks() const { return keys.empty() ? 0 : keys.front().size(); }
    std::size_t segments() const { return paths.size(); }
};

/// @brief Match consecutive models and chain the matches into tracks.
/// @param progress reports "morph" per segment.
/// @throws uos::Error for fewer than two models, an empty or bad model.
Morph build_morph(const std::vector<SphereSet>& models, const MorphOptions& options = {},
                  const Progress& progress = {});

/// @brief The in-between at @p factor in [0, 1] over the whole chain (segment s covers
/// [s/S, (s+1)/S]): centres on their paths, radii linear. factor 0 gives keys[0] and 1
/// gives keys[K-1] exactly. Values outside [0, 1] are clamped.
SphereSet interpolate_morph(const Morph& morph, double factor);

}  // namespace uos
