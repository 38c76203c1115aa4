/// @file conversion_route.h
/// @brief The one entry point of mesh conversion: the routes, their names and defaults, and
/// the automatic choice. The CLI, the Python module and the add-on parse names with these
/// functions and forward; none of them chooses a route itself.
#pragma once
#include <string>
#include <vector>

#include "uos/convert/convert.h"
#include "uos/core/range_scan.h"
#include "uos/convert/internal/scan_verification.h"
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief How a source becomes boundary points.
enum class Route {
    Auto,      ///< volume for a closed mesh, winding for any other mesh with faces
    Volume,    ///< level set by OpenVDB's flood fill (thesis 3.2); closed meshes
    Winding,   ///< level set signed by the generalized winding number; any mesh with faces, oriented points
    Vertices,  ///< the mesh's vertices and normals, four-dot-product test (thesis 3.5)
    RayCast,   ///< ray-cast from several views, then the scan route (thesis 3.4)
    Scan,      ///< range scans / point clouds with directions (thesis 3.3); not a mesh route
};

/// @brief Every route, in the order menus list them.
const std::vector<Route>& all_routes();

/// @brief "auto", "volume", "winding", "vertices", "raycast" or "scan".
const char* route_name(Route route);

/// @brief One line saying when the route is right (for --help and tooltips).
const char* route_description(Route route);

/// @brief The route named @p name (case-insensitive; "ray-cast" and "ray_cast" too).
/// @throws uos::Error listing the names for an unknown one.
Route parse_route(const std::string& name);

/// @brief "auto", "view-rays", "sight-lines", "both" or "none".
const char* verification_name(Verification method);

/// @brief The verification named @p name ("view rays" and "view_rays" are also read).
/// @throws uos::Error listing the names for an unknown one.
Verification parse_verification(const std::string& name);

/// @brief The route a mesh takes, and why (for Auto).
struct RouteChoice {
    Route route = Route::Volume;
    std::string reason;  ///< e.g. "mesh not closed (64 border edges)"; empty when asked for
};

/// @brief Resolve @p requested for @p mesh: Auto gives Volume for a closed mesh (CGAL:
/// a polygon mesh without border edges) and Winding for every other mesh with faces.
/// @throws uos::Error for Scan (not a mesh route) or a mesh without triangles.
RouteChoice choose_mesh_route(const TriangleMesh& mesh, Route requested);

/// @brief Everything a mesh conversion may use, with the defaults every front end shares.
struct MeshConversionOptions {
    Route route = Route::Auto;
    /// Voxel size or resolution (the ray spacing for RayCast), min radius, memory limit,
    /// shell thickness (Winding and RayCast) and the winding number's beta.
    ConvertOptions convert;
    int views = 14;                      ///< RayCast: view directions (ray_cast_sampling.h)
    VerificationOptions verification;    ///< RayCast: verification of the scan route
};

/// @brief Convert @p mesh by the route @p options.route resolves to (choose_mesh_route);
/// ConvertResult::route and ::route_reason say which and why.
/// @throws uos::Error as the route does.
ConvertResult convert_mesh_route(const TriangleMesh& mesh, const MeshConversionOptions& options,
                                 const Progress& progress = {});

/// @brief The route a point cloud takes for @p requested: Auto and Scan give Scan (thesis
/// 3.3), Winding gives Winding (the points' own winding number, convert_points_winding).
/// @throws uos::Error for any other route.
Route choose_scan_route(Route requested);

/// @brief Convert @p scan by the route choose_scan_route gives for @p options.route. The
/// winding route uses each point's normal: a point with only a direction (view -1) takes it
/// as its outward normal; a point seen from a view gets a normal fitted to its neighbours,
/// turned towards its viewer (point_splats.h: outward_normals), with a warning saying how many.
/// @throws uos::Error as the route does.
ConvertResult convert_scan_route(const RangeScan& scan, const MeshConversionOptions& options,
                                 const Progress& progress = {});

}  // namespace uos
