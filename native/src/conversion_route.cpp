#include "uos/conversion_route.h"

#include <algorithm>
#include <cctype>

#include "uos/error.h"
#include "uos/mesh_topology.h"
#include "uos/point_splats.h"
#include "uos/ray_cast_sampling.h"

namespace uos {
namespace {

std::string normalised(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == ' ' || c == '_') c = '-';
        out += char(std::tolower(static_cast<unsigned char>(c)));
    }
    return out;
}

}  // namespace

const std::vector<Route>& all_routes() {
    static const std::vector<Route> routes = {Route::Auto,     Route::Volume,  Route::Winding,
                                              Route::Vertices, Route::RayCast, Route::Scan};
    return routes;
}

const char* route_name(Route route) {
    switch (route) {
        case Route::Auto: return "auto";
        case Route::Volume: return "volume";
        case Route::Winding: return "winding";
        case Route::Vertices: return "vertices";
        case Route::RayCast: return "raycast";
        case Route::Scan: return "scan";
    }
    return "?";
}

const char* route_description(Route route) {
    switch (route) {
        case Route::Auto: return "volume for closed meshes, winding for every other mesh with faces";
        case Route::Volume: return "level set by flood fill (thesis 3.2): closed meshes; leaks through holes";
        case Route::Winding:
            return "level set signed by the generalized winding number: open, holed, soups, overlapping or "
                   "flipped parts, and oriented point clouds; sheets become shells";
        case Route::Vertices: return "the mesh's own vertices and normals, four-dot-product test (thesis 3.5)";
        case Route::RayCast: return "ray-cast from several views, then the scan route (thesis 3.4)";
        case Route::Scan: return "range scans and point clouds with normals or view directions (thesis 3.3)";
    }
    return "";
}

Route parse_route(const std::string& name) {
    const std::string n = normalised(name);
    if (n == "ray-cast") return Route::RayCast;
    for (Route r : all_routes())
        if (n == route_name(r)) return r;
    std::string names;
    for (Route r : all_routes()) names += std::string(names.empty() ? "" : ", ") + route_name(r);
    throw Error("unknown source '" + name + "': use one of " + names);
}

const char* verification_name(Verification method) {
    switch (method) {
        case Verification::Auto: return "auto";
        case Verification::ViewRays: return "view-rays";
        case Verification::SightLines: return "sight-lines";
        case Verification::Both: return "both";
        case Verification::None: return "none";
    }
    return "?";
}

Verification parse_verification(const std::string& name) {
    const std::string n = normalised(name);
    for (Verification v : {Verification::Auto, Verification::ViewRays, Verification::SightLines, Verification::Both,
                           Verification::None})
        if (n == verification_name(v)) return v;
    throw Error("unknown verification '" + name + "': use one of auto, view-rays, sight-lines, both, none");
}

RouteChoice choose_mesh_route(const TriangleMesh& mesh, Route requested) {
    if (requested == Route::Scan)
        throw Error("the scan route reads range scans and point clouds (points with normals or view directions), "
                    "not meshes");
    if (mesh.triangles.empty()) throw Error("the mesh has no faces");
    if (requested != Route::Auto) return {requested, ""};
    const MeshTopology topo = mesh_topology(mesh);
    if (topo.is_polygon_mesh && topo.closed) return {Route::Volume, "closed mesh"};
    if (!topo.is_polygon_mesh) return {Route::Winding, "mesh not closed (not a manifold surface)"};
    return {Route::Winding, "mesh not closed (" + std::to_string(topo.border_edges) + " border edges)"};
}

ConvertResult convert_mesh_route(const TriangleMesh& mesh, const MeshConversionOptions& options,
                                 const Progress& progress) {
    validate_mesh(mesh, "mesh");
    const RouteChoice choice = choose_mesh_route(mesh, options.route);
    ConvertResult result;
    switch (choice.route) {
        case Route::Volume: result = convert_mesh(mesh, options.convert, progress); break;
        case Route::Winding: result = convert_mesh_winding(mesh, options.convert, progress); break;
        case Route::Vertices: result = convert_mesh_vertices(mesh, options.convert, progress); break;
        case Route::RayCast: {
            RayCastOptions rays;
            rays.views = options.views;
            rays.spacing = options.convert.voxel_size;
            rays.resolution = options.convert.resolution;
            rays.shell_thickness = options.convert.shell_thickness;
            result = convert_mesh_raycast(mesh, options.convert, rays, options.verification, progress);
            break;
        }
        default: throw Error(std::string("route ") + route_name(choice.route) + " does not take a mesh");
    }
    result.route = route_name(choice.route);
    result.route_reason = choice.reason;
    return result;
}

Route choose_scan_route(Route requested) {
    if (requested == Route::Auto || requested == Route::Scan) return Route::Scan;
    if (requested == Route::Winding) return Route::Winding;
    throw Error(std::string("a point cloud takes the scan or winding route, not ") + route_name(requested));
}

ConvertResult convert_scan_route(const RangeScan& scan, const MeshConversionOptions& options,
                                 const Progress& progress) {
    const Route route = choose_scan_route(options.route);
    ConvertResult result;
    if (route == Route::Scan) {
        result = convert_scan(scan, options.convert, options.verification, progress);
    } else {
        RangeScan checked = scan;
        validate_scan(checked, "scan");
        std::size_t fitted = 0;
        progress.report("normals", 0.0);
        const auto normals = outward_normals(checked, &fitted);
        progress.report("normals", 1.0);
        result = convert_points_winding(checked.points, normals, options.convert, progress);
        if (fitted)
            result.warnings.insert(result.warnings.begin(),
                                   std::to_string(fitted) + " of " + std::to_string(checked.size()) +
                                       " points had a view direction, not a normal: their normals were fitted "
                                       "to their neighbours and turned to face the viewer");
    }
    result.route = route_name(route);
    result.route_reason = options.route == Route::Auto ? "point cloud" : "";
    return result;
}

}  // namespace uos
