/// @file convert.h
/// @brief The generation pipeline: source -> boundary points -> Delaunay spheres -> inside spheres.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "uos/core/progress.h"
#include "uos/measure/radius_histogram.h"
#include "uos/core/range_scan.h"
#include "uos/convert/ray_cast_sampling.h"
#include "uos/convert/internal/scan_verification.h"
#include "uos/core/sphere_set.h"
#include "uos/core/triangle_mesh.h"
#include "uos/core/volume_grid.h"

namespace uos {

/// @brief Options of the routes (voxel size, resolution and memory limit are for the mesh route).
struct ConvertOptions {
    double voxel_size = 0.0;   ///< mesh route: voxel size in world units; 0 = from resolution
    int resolution = 128;      ///< mesh route: voxels along the longest bounding-box side
    double min_radius = 0.0;   ///< drop spheres smaller than this (thesis 3.6)
    double memory_limit_gb = 8.0;  ///< refuse work estimated to need more memory than this
    int histogram_bins = 32;
    bool keep_boundary_points = false;  ///< also return the boundary points (tests, display)
    /// Winding route: sheets (surfaces enclosing nothing) become shells this thick, world
    /// units; 0 = 2 voxels; negative = none.
    double shell_thickness = 0.0;
    double winding_beta = 2.0;  ///< winding route: accuracy of the fast winding number
};

/// @brief What a conversion made and measured.
struct ConvertResult {
    SphereSet spheres;                   ///< the inside spheres, sorted canonically
    std::size_t boundary_point_count = 0;
    std::size_t delaunay_sphere_count = 0;  ///< all finite tetrahedra, inside and outside
    std::size_t removed_small = 0;       ///< inside spheres dropped by min_radius
    double voxel_size = 0.0;             ///< the voxel size used (0 for the vertex route)
    RadiusHistogram histogram;
    std::vector<std::string> warnings;   ///< things the user should know; the result is usable
    std::vector<std::pair<std::string, double>> stage_seconds;
    std::vector<Vec3> boundary_points;   ///< filled when keep_boundary_points
    // Scan and ray-cast routes (thesis 3.3, 3.4):
    std::size_t four_dot_inside = 0;     ///< spheres that passed the four-dot-product test (and the size check)
    VerificationReport verification;     ///< what the verification removed
    std::size_t skin_spheres = 0;        ///< spheres added behind points no kept sphere touched
    std::size_t view_count = 0;          ///< views of the scan (ray-cast: directions)
    // Winding route:
    std::size_t shell_voxels = 0;        ///< voxels inside shells made of sheets (surfaces enclosing nothing)
    double shell_thickness = 0.0;        ///< the shells' thickness (0: no sheets)
    // Set by convert_mesh_route (conversion_route.h):
    std::string route;                   ///< the route taken ("volume", "winding", ...)
    std::string route_reason;            ///< why, when the route was chosen automatically
};

/// @brief Volume route (thesis 3.2) on a grid with its inside rule.
/// @throws uos::Error when the grid has no inside or no outside voxel, or a non-uniform transform.
ConvertResult convert_volume(const VolumeGrid& volume, const ConvertOptions& options,
                             const Progress& progress = {});

/// @brief Mesh route: world-space mesh -> narrow-band level set -> volume route.
/// @throws uos::Error for an invalid mesh, a voxel size over the memory limit, or a mesh
/// that encloses nothing at this voxel size (open or degenerate).
ConvertResult convert_mesh(const TriangleMesh& mesh, const ConvertOptions& options,
                           const Progress& progress = {});

/// @brief Winding-number route: any triangles (open, holed, soups, overlapping or flipped
/// parts) -> the winding-number solid with shells for sheets (winding_number_solid.h) ->
/// volume route. Guarantees (a)-(d) of the thesis hold relative to that solid.
/// @throws uos::Error for an invalid mesh, a voxel size over the memory limit, or a mesh
/// that encloses nothing and has no sheet.
ConvertResult convert_mesh_winding(const TriangleMesh& mesh, const ConvertOptions& options,
                                   const Progress& progress = {});

/// @brief Winding-number route for oriented points (Barill et al. 2018): each point stands
/// for the surface area around it (point_splats.h), so w of the points is defined like that
/// of a mesh; then the winding-number solid (splats taken as oriented, not welded; sheets of
/// points become shells) and the volume route. Normals that point inwards as a whole
/// (negative enclosed volume) are flipped, with a warning.
/// @param normals outward, per point (need not be unit; none may be zero).
/// @throws uos::Error for mismatched lengths, non-finite or zero values, fewer than 2
/// distinct points, a voxel size over the memory limit, or points that enclose nothing.
ConvertResult convert_points_winding(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                     const ConvertOptions& options, const Progress& progress = {});

/// @brief Mesh-vertex route (thesis 3.5): Delaunay of the vertices, classified by the
/// four-dot-product test with outward vertex normals.
ConvertResult convert_mesh_vertices(const TriangleMesh& mesh, const ConvertOptions& options,
                                    const Progress& progress = {});

/// @brief Point route: points with the direction each is seen from (outward normals),
/// classified by the four-dot-product test.
ConvertResult convert_oriented_points(const std::vector<Vec3>& points,
                                      const std::vector<Vec3>& directions,
                                      const ConvertOptions& options,
                                      const Progress& progress = {});

/// @brief Scan route (thesis 3.3): Delaunay spheres of the scan's points, kept when all four
/// defining points see their outside (and the sphere is no larger than the points' bounding
/// sphere: larger ones come from flat tetrahedra), then verified (scan_verification.h); points that no
/// kept sphere touches then get a skin sphere (VerificationOptions::skin_radius).
/// @throws uos::Error for an invalid scan, fewer than 4 distinct points, or no sphere left.
ConvertResult convert_scan(const RangeScan& scan, const ConvertOptions& options,
                           const VerificationOptions& verification = {}, const Progress& progress = {});

/// @brief Ray-cast route (thesis 3.4): ray-cast @p mesh (any triangles: open, soup,
/// self-intersecting, several parts) from @p rays.views directions, then the scan route.
/// ConvertResult::voxel_size holds the ray spacing.
ConvertResult convert_mesh_raycast(const TriangleMesh& mesh, const ConvertOptions& options,
                                   const RayCastOptions& rays = {}, const VerificationOptions& verification = {},
                                   const Progress& progress = {});

/// @brief The voxel size the mesh route uses for @p mesh under @p options.
double mesh_voxel_size(const TriangleMesh& mesh, const ConvertOptions& options);

/// @brief Estimated peak bytes of the mesh route at @p voxel_size (from the surface area).
double estimate_mesh_route_bytes(const TriangleMesh& mesh, double voxel_size);

}  // namespace uos
