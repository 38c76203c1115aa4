/// @file scan_verification.h
/// @brief Verification of the spheres that passed the four-dot-product test (thesis 3.3.1):
/// the local test cannot see an outside sphere whose four points all see its outside
/// (fig. 3.12b), so the survivors are checked against what the scans saw.
#pragma once
#include <cstdint>
#include <vector>

#include "uos/convert/internal/delaunay_spheres.h"
#include "uos/core/progress.h"
#include "uos/core/range_scan.h"

namespace uos {

/// @brief Which verification runs after the four-dot-product test.
enum class Verification {
    Auto,        ///< sight lines, then view rays too when the scan's spacing delta is known
    ViewRays,    ///< ray-cast the spheres from the views; a first hit with no point within delta removes the sphere
    SightLines,  ///< remove every sphere a segment from a point towards its viewer crosses (delta unknown)
    Both,        ///< sight lines, then view rays
    None,        ///< the four-dot-product test alone
};

/// @brief Options of the verification.
struct VerificationOptions {
    Verification method = Verification::Auto;
    double delta = 0.0;        ///< view rays: a hit needs a point within this; 0 = 2 x the scan spacing
    double ray_spacing = 0.0;  ///< view rays: distance between rays; 0 = the scan spacing (else delta / 2)
    double tolerance = 0.0;    ///< sight lines: a sphere is crossed when a segment passes deeper than
                               ///< this inside it; 0 = 1/20 of the (estimated) spacing
    int views = 14;            ///< view rays for scans without views (normals) or with over 64: this many directions
    /// Points that no kept sphere touches get a sphere of this radius just behind them (on
    /// the side away from their viewer); 0 = the spacing; negative = none.
    double skin_radius = 0.0;
};

/// @brief What the verification did.
struct VerificationReport {
    Verification method = Verification::None;  ///< what ran (Auto resolved)
    std::size_t removed_by_sight_lines = 0;
    std::size_t removed_by_view_rays = 0;
    std::size_t rays = 0;          ///< view rays cast
    std::size_t rounds = 0;        ///< view-ray rounds until no first hit was removed
    double delta = 0.0;            ///< the delta used
    double spacing = 0.0;          ///< the scan spacing used (given, or estimated from the points)
};

/// @brief Throw uos::Error naming the first bad field of @p options (a negative or
/// non-finite delta, ray spacing or tolerance, a non-finite skin radius, fewer than 2 or
/// more than 1000 views), so that a caller can refuse them before any long work.
void check_verification_options(const VerificationOptions& options);

/// @brief The median distance from a point to its nearest other point (CGAL kd-tree): the
/// spacing of a scan whose spacing is not given.
double estimate_point_spacing(const std::vector<Vec3>& points);

/// @brief Remove from @p inside (1 = kept) every sphere crossed by a sight line: the
/// segment from a point towards its viewer (its scanner, or along its direction out of the
/// spheres' bounds). Sight lines of points without a view (normals) stop where they first
/// pass within half the spacing of another point beyond two spacings away, since beyond
/// that nothing says they are empty.
/// @returns the number of spheres removed.
std::size_t verify_by_sight_lines(const std::vector<DelaunaySphere>& spheres, std::vector<std::uint8_t>& inside,
                                  const RangeScan& scan, double tolerance, double spacing,
                                  const Progress& progress = {});

/// @brief Ray-cast the kept spheres from @p views at @p ray_spacing; where a ray's first hit
/// has no point of @p scan within @p delta, remove that sphere and follow the ray on, until
/// a hit is confirmed or the ray leaves. Runs in rounds (each round re-casts only the rays
/// whose first sphere was removed; at most 100,000 rounds) so the result does not depend on
/// thread timing.
/// @returns the number of spheres removed; @p report (when given) gets rays and rounds.
std::size_t verify_by_view_rays(const std::vector<DelaunaySphere>& spheres, std::vector<std::uint8_t>& inside,
                                const RangeScan& scan, const std::vector<ScanView>& views, double delta,
                                double ray_spacing, VerificationReport* report = nullptr,
                                const Progress& progress = {});

/// @brief Run the verification @p options ask for on the spheres marked in @p inside.
VerificationReport verify_scan_spheres(const std::vector<DelaunaySphere>& spheres,
                                       std::vector<std::uint8_t>& inside, const RangeScan& scan,
                                       const VerificationOptions& options, const Progress& progress = {});

}  // namespace uos
