/// @file sphere_matching.h
/// @brief Correspondence between the spheres of two models (thesis 6.3): alignment, the
/// normalised sphere distance and the optimal bipartite matching with the rule for the
/// spheres left over.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "uos/match/internal/assignment.h"
#include "uos/core/progress.h"
#include "uos/match/sphere_features.h"
#include "uos/core/sphere_set.h"

namespace uos {

/// @brief Weights of the sphere distance d = wp dp/4 + ws ds/0.25 + wf df/16, each in [0, 1]
/// (thesis 6.4.2: every term scaled by its nominal maximum, so d is at most 3 but for the
/// feature term, which reaches 2 for arms that cancel against arms pointing one way).
struct MatchWeights {
    double position = 1.0;
    double size = 1.0;
    double feature = 1.0;
};

/// @brief How the two models are put in a common frame before matching.
enum class Alignment {
    /// Thesis 6.3.1: centres of mass together, principal axes of inertia of the union's
    /// solid together (of the four proper rotations doing so, the one whose spheres lie
    /// closest), each model scaled by the diameter of its smallest enclosing sphere.
    Moments,
    /// Keep the objects' own orientation: only centres of mass together and each model
    /// scaled by its enclosing diameter (thesis 6.4.2's normalisation).
    KeepTransforms,
};

/// @brief What to match by.
struct MatchOptions {
    MatchWeights weights;
    Alignment alignment = Alignment::Moments;
    /// Extra rounds of match + rigid registration in the normalised frame (thesis 6.4.2);
    /// a round is kept only when it lowers the shape distance, and the rounds stop at the
    /// first that does not or when the matching no longer changes.
    int iterations = 0;
    /// Guide the matching by parts (thesis 6.3.2): both models are segmented
    /// (segment_spheres), parts are matched like spheres, and a pair of spheres whose parts
    /// are not matched costs @c part_penalty more.
    bool segmentation = false;
    double part_penalty = 0.5;
};

/// @brief The correspondence. Every sphere of the larger model has exactly one partner and
/// every sphere of the smaller at least one (thesis 6.3.3 step 5b).
struct SphereMatch {
    /// (index in A, index in B); the first @c optimal_pairs are the optimal matching of the
    /// smaller model, the rest pair each left-over sphere with the partner of its nearest
    /// matched sphere in its own model. Sorted by neither: optimal pairs by the smaller
    /// model's index, then the left-overs by theirs.
    std::vector<std::array<std::uint32_t, 2>> pairs;
    std::vector<double> cost;                  ///< normalised distance of each pair, normally in [0, 3] (see MatchWeights); without the part penalty
    std::vector<Eigen::Quaterniond> rotation;  ///< each pair's local rotation, A towards B, in world axes
    std::size_t optimal_pairs = 0;
    double optimal_cost = 0.0;                 ///< sum of cost over the optimal pairs (the minimum, part penalties aside)
    double shape_distance = 0.0;               ///< mean cost over all pairs (thesis 6.4.2)
    /// The similarity taking A's world frame onto B's that the alignment found (4x4,
    /// column vectors): A's centre of mass to B's, scale by the ratio of enclosing
    /// diameters, and the rotation of the alignment and iterations.
    Eigen::Matrix4d alignment = Eigen::Matrix4d::Identity();
    int iterations = 0;                        ///< rounds of match + register done
};

/// @brief A model ready for matching: its spheres with their features, mass centre and
/// enclosing diameter (compute once, match against many).
struct MatchModel {
    SphereSet spheres;
    std::vector<SphereFeature> features;
    Vec3 centroid = Vec3::Zero();                          ///< of the union's solid
    Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();    ///< principal axes (columns), least inertia last
    Eigen::Vector3d moments = Eigen::Vector3d::Zero();     ///< principal moments of inertia along them
    double diameter = 1.0;                                 ///< of the smallest enclosing sphere
    std::vector<std::uint32_t> part;                       ///< segmentation (when asked for)
    std::uint32_t part_count = 0;
};

/// @brief Prepare @p spheres for matching (features, exact moments, enclosing sphere, and
/// the parts when @p with_parts).
/// @throws uos::Error for an empty or bad set.
MatchModel prepare_match_model(const SphereSet& spheres, bool with_parts = false);

/// @brief Match the spheres of @p a to those of @p b: normalise and align them, then find
/// the exact minimum-cost matching of the smaller model into the larger one under the
/// sphere distance (certified over all pairs, not only near ones), and give the left-over
/// spheres of the larger model the partner of their nearest matched neighbour.
/// @param progress reports "match" (per round).
/// @throws uos::Error for empty or bad sets or weights outside [0, 1] (all zero included).
SphereMatch match_spheres(const SphereSet& a, const SphereSet& b, const MatchOptions& options = {},
                          const Progress& progress = {});

/// @brief Candidate pairs (index in A, index in B) carried from one matching of two models
/// to the next: the optimal matching starts from these as well as from near pairs, and
/// they are replaced by the pairs its certified graph ended with.
struct MatchCandidates {
    std::vector<std::array<std::uint32_t, 2>> pairs;
    Assignment solution;  ///< the last assignment on them, with its duals
    bool b_rows = false;  ///< its rows were B's spheres
    /// The solution starts the next solve when the pairs number over this many per row: a
    /// cold solve of a dense graph is slow and the carried duals make its augmenting paths
    /// short, while on a sparse one a cold solve beats repairing an assignment whose
    /// near-tied pairs the move reordered.
    std::size_t warm_above = 100;
};

/// @brief As match_spheres(), on prepared models (must have parts when options ask for them).
SphereMatch match_models(const MatchModel& a, const MatchModel& b, const MatchOptions& options = {},
                         const Progress& progress = {});

/// @brief Match in a frame given by the caller: A is mapped by @p a_to_b (a similarity
/// or affine map into B's world frame) and both are then normalised by B's centre of mass
/// and diameter. Used by registration; no alignment or iteration. With @p candidates (see
/// MatchCandidates) a sequence of matchings under small moves is faster; the result is the
/// same optimum.
SphereMatch match_models_in_frame(const MatchModel& a, const MatchModel& b,
                                  const Eigen::Matrix4d& a_to_b, const MatchOptions& options = {},
                                  MatchCandidates* candidates = nullptr);

}  // namespace uos
