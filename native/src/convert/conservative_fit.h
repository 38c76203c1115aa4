// The conservative pass of the budget fit (internal): from the balanced fit's balls to a
// union that provably contains the mesh's solid.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "convert/fit_support.h"
#include "uos/core/progress.h"

namespace uos::detail {

/// Points of the surface such that every surface point lies within @p radius of one: each
/// triangle's barycentric lattice, fine enough that its sub-triangles' longest edge is at
/// most 1.5 x @p radius (a point of a triangle is within 2/3 of its longest edge of a corner).
std::vector<Vec3> covering_surface_samples(const TriangleMesh& mesh, double radius);

/// Grow each ball just enough to hold, with @p slack, the samples it reaches with the least
/// growth, then shrink each back as far as the samples only it holds allow (never below its
/// radius before growing): afterwards every sample lies inside some ball by @p slack.
void grow_to_cover(std::vector<Ball>& balls, const std::vector<Vec3>& samples, double slack);

/// Where the union may leave a hole inside the solid: the vertices of the balls' power
/// diagram that no ball holds and that lie inside the mesh. A bounded component of the
/// union's complement (a cavity) holds a local maximum of the power distance min_j(|x-c_j|^2
/// - r_j^2), and those are power-diagram vertices: with the surface covered and none of
/// these, the union contains the solid.
struct PowerHole {
    Vec3 x;                              ///< the power-diagram vertex no ball holds
    std::array<std::uint32_t, 4> balls;  ///< the balls of least power distance there
};
std::vector<PowerHole> uncovered_power_vertices_inside(const std::vector<Ball>& balls, const MeshDistance& dist);

/// The most union surface samples protrusion() measures at.
constexpr std::size_t kMaxProtrusionSamples = 150000;

/// The union's surface samples @p us (with the ball @p uo each lies on; at @p spacing, or
/// coarser where that would give more than kMaxProtrusionSamples) and their residuals
/// @p ur, the negated signed distance to the mesh (> 0 inside); returns the protrusion
/// objective: the largest distance outside (also in @p worst_out) plus twice the mean, over
/// all samples, of the distances outside.
double protrusion(const std::vector<Ball>& balls, const MeshDistance& dist, double spacing, std::vector<Vec3>& us,
                  std::vector<std::uint32_t>& uo, std::vector<double>& ur, double* worst_out = nullptr);

struct ConservativeFit {
    std::vector<Ball> balls;
    double covering_radius = 0;   ///< every surface point is within this of a certifying sample
    std::size_t cover_samples = 0;
    double worst_gap = 0;         ///< bound on how far the solid reaches outside the union
    double worst_protrusion = 0;  ///< measured: union surface samples outside the mesh
    bool certified = false;
};

/// @brief From @p balls (the balanced fit) to a union containing the solid: grow_to_cover
/// on covering_surface_samples at 1/1000 of @p diag (their covering radius is the slack), then
/// the inside is certified by uncovered_power_vertices_inside (a found vertex grows the four
/// balls of its power cell to hold it, up to 16 rounds; certified when none is left and the
/// gap bound is 0). The protrusion is measured on the union's surface
/// samples at min(1.5 x @p sample_spacing, 1/500 of @p diag).
ConservativeFit conservative_fit(const TriangleMesh& mesh, const MeshDistance& dist, std::vector<Ball> balls,
                                 double sample_spacing, double diag, const Progress& progress);

}  // namespace uos::detail
