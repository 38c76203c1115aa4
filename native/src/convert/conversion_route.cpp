#include "uos/convert/conversion_route.h"

#include <algorithm>
#include <cctype>
#include <limits>
#include <optional>
#include <sstream>

#include "uos/core/error.h"
#include "uos/core/mesh_topology.h"
#include "uos/convert/internal/point_splats.h"
#include "uos/convert/ray_cast_sampling.h"
#include "convert/model_scale.h"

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

namespace {

/// The options of the point routes (vertices, ray casting, scans) in @p scale's working units.
MeshConversionOptions working_options(MeshConversionOptions o, const detail::ModelScale& scale) {
    o.convert = scale.options(o.convert);
    auto& v = o.verification;
    v.delta = scale.length(v.delta);
    v.ray_spacing = scale.length(v.ray_spacing);
    v.tolerance = scale.length(v.tolerance);
    v.skin_radius = scale.length(v.skin_radius);
    return o;
}

/// Run @p convert in @p scale's working units when it is not the identity, the result (and the
/// numbers of any error, which say so) in model units.
template <class Convert>
ConvertResult in_model_units(const detail::ModelScale& scale, const MeshConversionOptions& options,
                             Convert&& convert) {
    if (scale.identity()) return convert(options);
    ConvertResult result;
    try {
        result = convert(working_options(options, scale));
    } catch (const Cancelled&) {
        throw;
    } catch (const Error& e) {
        std::ostringstream s;
        s << e.what() << " (lengths in this message are in units of " << scale.factor
          << " model units, from the model's centre: it was rescaled to work at its scale)";
        throw Error(s.str());
    }
    scale.to_model(result);
    detail::apply_min_radius(result, options.convert.min_radius, options.convert.histogram_bins);
    return result;
}

}  // namespace

ConvertResult convert_mesh_route(const TriangleMesh& mesh, const MeshConversionOptions& options,
                                 const Progress& progress) {
    validate_mesh(mesh, "mesh");
    require_area(mesh, "mesh");
    const RouteChoice choice = choose_mesh_route(mesh, options.route);
    // The grid routes rescale themselves (convert.cpp); the point routes work near unit size.
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const auto scale = detail::ModelScale::for_bounds(lo, hi);
    std::optional<TriangleMesh> working;
    const auto scaled_mesh = [&]() -> const TriangleMesh& {
        if (scale.identity()) return mesh;
        if (!working) working = scale.mesh(mesh);
        return *working;
    };
    ConvertResult result;
    switch (choice.route) {
        case Route::Volume: result = convert_mesh(mesh, options.convert, progress); break;
        case Route::Winding: result = convert_mesh_winding(mesh, options.convert, progress); break;
        case Route::Vertices:
            result = in_model_units(scale, options, [&](const MeshConversionOptions& o) {
                return convert_mesh_vertices(scaled_mesh(), o.convert, progress);
            });
            break;
        case Route::RayCast:
            result = in_model_units(scale, options, [&](const MeshConversionOptions& o) {
                RayCastOptions rays;
                rays.views = o.views;
                rays.spacing = o.convert.voxel_size;
                rays.resolution = o.convert.resolution;
                rays.shell_thickness = o.convert.shell_thickness;
                return convert_mesh_raycast(scaled_mesh(), o.convert, rays, o.verification, progress);
            });
            break;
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
        Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
        for (const Vec3& p : scan.points)
            if (p.allFinite()) {
                lo = lo.cwiseMin(p);
                hi = hi.cwiseMax(p);
            }
        const auto scale = detail::ModelScale::for_bounds(lo, hi);
        result = in_model_units(scale, options, [&](const MeshConversionOptions& o) {
            if (scale.identity()) return convert_scan(scan, o.convert, o.verification, progress);
            RangeScan working = scan;
            for (Vec3& p : working.points) p = scale.point(p);
            for (ScanView& v : working.views)
                if (v.has_position) v.position = scale.point(v.position);
            working.spacing = scale.length(working.spacing);
            return convert_scan(working, o.convert, o.verification, progress);
        });
    } else {
        RangeScan checked = scan;
        validate_scan(checked, "scan");
        std::size_t fitted = 0;
        const Progress normal_part = progress.slice(0.0, 0.05);
        normal_part.report("normals", 0.0);
        const auto normals = outward_normals(checked, &fitted);
        normal_part.report("normals", 1.0);
        result = convert_points_winding(checked.points, normals, options.convert, progress.slice(0.05, 1.0));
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
