// uos: the command-line tool over the union-of-spheres library.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "option_checks.h"
#include "batch_command.h"
#include "match_commands.h"
#include "mesh_command.h"
#include "robot_command.h"
#include "uos/convert/conversion_route.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/io/mesh_io.h"
#include "uos/core/mesh_topology.h"
#include "uos/core/output_path.h"
#include "uos/io/point_cloud_io.h"
#include "uos/core/range_scan.h"
#include "uos/convert/fit_spheres.h"
#include "uos/measure/radius_histogram.h"
#include "uos/simplify/simplify.h"
#include "uos/measure/surface_distance.h"
#include "uos/measure/union_measures.h"
#include "uos/measure/volume_overlap.h"
#include "uos/io/sphere_io.h"
#include "uos/core/volume_grid.h"
#include "uos/core/version.h"

namespace {

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

/// Progress on stderr: one line per stage when it ends (the next one begins, or the whole
/// work is done), with the seconds since the start and the part of the whole done.
uos::Progress stderr_progress(bool quiet) {
    if (quiet) return {};
    struct State {
        std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
        std::string stage;
        double fraction = 0;
        bool printed = false;
    };
    auto st = std::make_shared<State>();
    return uos::Progress([st](const std::string& stage, double fraction) {
        const auto line = [&] {
            const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - st->start).count();
            std::fprintf(stderr, "  %-20s done  (%.2f s, %3.0f%%)\n", st->stage.c_str(), s, 100.0 * st->fraction);
            st->printed = true;
        };
        if (stage != st->stage) {
            if (!st->stage.empty() && !st->printed) line();
            st->stage = stage;
            st->printed = false;
        }
        st->fraction = fraction;
        if (fraction >= 1.0 && !st->printed) line();
        return true;
    });
}

struct ConvertArgs {
    std::vector<std::string> inputs;
    std::string output;
    std::optional<double> voxel_size;
    std::optional<int> resolution;
    double min_radius = 0.0;
    std::string grid;
    std::optional<double> threshold;
    std::string inside;
    std::string source = "auto";  ///< a route name (uos::parse_route); auto: the library chooses
    std::optional<double> memory_limit_gb;
    std::optional<int> views;
    std::optional<double> shell_thickness;
    std::optional<std::string> verification;
    std::optional<double> delta;
    bool ascii = false;
    bool quiet = false;
};

/// Prefix @p what with @p path unless it already names it.
std::string naming(const std::string& path, const std::string& what) {
    return what.find(path) == std::string::npos ? path + ": " + what : what;
}

/// The options given on the command line that @p route does not use, as "--a, --b".
/// @p route is "vdb" (a .vdb grid) or a route name of uos::route_name.
std::string inapplicable(const ConvertArgs& a, const std::string& route) {
    const bool vdb = route == "vdb", volume = route == "volume", winding = route == "winding",
               raycast = route == "raycast", scan = route == "scan";
    const bool voxels = volume || winding || raycast;
    std::vector<std::string> bad;
    if (!vdb && !a.grid.empty()) bad.push_back("--grid");
    if (!vdb && a.threshold) bad.push_back("--threshold");
    if (!vdb && !a.inside.empty()) bad.push_back("--inside");
    if (!voxels && a.voxel_size) bad.push_back("--voxel-size");
    if (!voxels && a.resolution) bad.push_back("--resolution");
    if (!voxels && a.memory_limit_gb) bad.push_back("--memory-limit");
    if (!(raycast || scan) && a.views) bad.push_back("--views");
    if (!(winding || raycast) && a.shell_thickness) bad.push_back("--shell-thickness");
    if (!(raycast || scan) && a.verification) bad.push_back("--verification");
    if (!(raycast || scan) && a.delta) bad.push_back("--delta");
    std::string s;
    for (const auto& b : bad) s += (s.empty() ? "" : ", ") + b;
    return s;
}

/// What each route uses, for the error message.
const char* route_options(const std::string& route) {
    if (route == "vdb") return "a .vdb grid takes --grid, --threshold, --inside and --min-radius";
    if (route == "volume") return "--source volume takes --voxel-size or --resolution and --memory-limit";
    if (route == "winding")
        return "--source winding takes --voxel-size or --resolution, --shell-thickness and --memory-limit";
    if (route == "vertices") return "--source vertices uses the mesh's own vertices (only --min-radius applies)";
    if (route == "raycast")
        return "--source raycast takes --voxel-size (ray spacing) or --resolution, --views, --shell-thickness, "
               "--verification, --delta and --memory-limit";
    return "--source scan takes --views (view rays for points with normals only), --verification and --delta";
}

/// Throw the "options a route does not use are errors" error for @p route, if any.
/// @p chosen says how auto came to it ("" when --source named it).
void check_applicable(const ConvertArgs& a, const std::string& input, const std::string& route,
                      const std::string& chosen) {
    const std::string bad = inapplicable(a, route);
    if (bad.empty()) return;
    throw uos::Error(input + ": " + bad + " do" + (bad.find(',') == std::string::npos ? "es" : "") +
                     " not apply here" + (chosen.empty() ? "" : "; " + chosen) + "; " + route_options(route));
}

std::string describe_views(const uos::RangeScan& scan) {
    if (scan.views.empty()) return "normals only";
    if (scan.views.size() == 1 && scan.views[0].has_position) {
        const auto& p = scan.views[0].position;
        char buf[120];
        std::snprintf(buf, sizeof buf, "scanner at (%g, %g, %g)", p.x(), p.y(), p.z());
        return buf;
    }
    return std::to_string(scan.views.size()) + (scan.views.size() == 1 ? " view" : " views");
}

std::string out_of_memory(const std::string& route) {
    if (route == "raycast") return "out of memory; use a larger --voxel-size or --verification sight-lines";
    if (route == "scan") return "out of memory; try --verification sight-lines";
    if (route == "volume" || route == "winding") return "out of memory; use a larger --voxel-size";
    return "out of memory";
}

/// The conversion @p convert returns, with its errors naming @p what (the input file or
/// files): a library error or running out of memory becomes one uos::Error "WHAT: ...",
/// the latter with a hint for @p route; a cancel passes through as it is.
template <class Convert>
uos::ConvertResult naming_errors(const std::string& what, const std::string& route, Convert&& convert) {
    try {
        return convert();
    } catch (const uos::Cancelled&) {
        throw;
    } catch (const uos::Error& e) {
        throw uos::Error(what + ": " + e.what());
    } catch (const std::bad_alloc&) {
        throw uos::Error(what + ": " + out_of_memory(route));
    }
}

int run_convert(const ConvertArgs& a) {
    uos::check_output_path(a.output, uos::OutputKind::Spheres);  // before any work
    uos::check_output_not_input(a.output, a.inputs);
    const std::string& input = a.inputs.front();
    const std::string ext = lower_extension(input);

    // The route: the input's kind fixes it for a .vdb grid (volume) and a point-cloud PLY
    // (scan); a mesh takes the route the library chooses for --source (uos::choose_mesh_route).
    const uos::Route requested = uos::parse_route(a.source);
    const bool asked = requested != uos::Route::Auto;
    std::string route;  // "vdb", "scan" or a mesh route's name; empty until the mesh is read (auto)
    std::string kind;   // why auto took the vdb or scan route
    bool points = false;  // point-cloud PLY input(s): the scan or the winding route
    if (ext == ".vdb") {
        if (asked && requested != uos::Route::Volume)
            throw uos::Error(input + ": a .vdb file takes --source volume only");
        route = "vdb";
        kind = ".vdb grid";
    } else if (ext == ".ply" && uos::is_point_cloud_ply(input)) {
        points = true;
        try {
            route = uos::route_name(uos::choose_scan_route(requested));
        } catch (const uos::Error& e) {
            throw uos::Error(input + ": a point-cloud PLY (vertices, no faces) takes --source scan or winding, not "
                                     "--source " + a.source);
        }
        kind = a.inputs.size() > 1 ? "point-cloud PLY files" : "point-cloud PLY";
    } else {
        if (requested == uos::Route::Scan)
            throw uos::Error(input + ": --source scan reads point-cloud PLY files (x y z with normals, view "
                                     "directions or a scanner position, no faces); this is not one");
        if (asked) route = uos::route_name(requested);
    }
    if (a.inputs.size() > 1 && !points)
        throw uos::Error(input + ": several INPUT files are only for point-cloud PLY files (one per scanner "
                                 "position)");
    if (!route.empty()) check_applicable(a, input, route, "");
    for (std::size_t i = 1; i < a.inputs.size(); ++i)
        if (lower_extension(a.inputs[i]) != ".ply" || !uos::is_point_cloud_ply(a.inputs[i]))
            throw uos::Error(a.inputs[i] + ": not a point-cloud PLY (x y z with normals, view directions or a "
                                           "scanner position, no faces); several INPUT files must all be those");

    // Only what was given is set: every default is the library's.
    uos::MeshConversionOptions mesh_options;
    uos::ConvertOptions& options = mesh_options.convert;
    options.min_radius = a.min_radius;
    if (a.memory_limit_gb) options.memory_limit_gb = *a.memory_limit_gb;
    if (a.voxel_size) {
        if (!(*a.voxel_size > 0))
            throw uos::Error(input + ": --voxel-size must be positive");
        options.voxel_size = *a.voxel_size;
    }
    if (a.resolution) options.resolution = *a.resolution;
    if (a.shell_thickness) {
        if (!std::isfinite(*a.shell_thickness))
            throw uos::Error(input + ": --shell-thickness must be a finite number");
        options.shell_thickness = *a.shell_thickness;
    }
    uos::VerificationOptions& verification = mesh_options.verification;
    if (a.verification) verification.method = uos::parse_verification(*a.verification);
    if (a.delta) {
        if (!(std::isfinite(*a.delta) && *a.delta >= 0))
            throw uos::Error(input + ": --delta must be a finite number >= 0 (0 = 2 x the spacing)");
        if (verification.method == uos::Verification::SightLines || verification.method == uos::Verification::None)
            throw uos::Error(input + ": --delta is for view-ray verification, not --verification " + *a.verification);
        verification.delta = *a.delta;
    }
    if (a.views) {
        if (*a.views < 2) throw uos::Error(input + ": --views must be at least 2");
        verification.views = *a.views;
        mesh_options.views = *a.views;
    }

    const auto progress = stderr_progress(a.quiet);
    uos::ConvertResult result;
    double scan_spacing = 0.0;  // scan route: the spacing the files give (0: unknown)
    std::string what = input;   // names the input(s) in errors of the conversion
    if (route == "vdb") {
        auto grid = uos::read_vdb_grid(input, a.grid);
        uos::VolumeGrid volume = uos::default_volume(grid);
        if (a.threshold) volume.threshold = static_cast<float>(*a.threshold);
        if (a.inside == "below") volume.rule = uos::InsideRule::Below;
        if (a.inside == "above") volume.rule = uos::InsideRule::Above;
        if (!a.quiet)
            std::fprintf(stderr, "%s: grid '%s', inside %s %g\n", input.c_str(), grid->getName().c_str(),
                         volume.rule == uos::InsideRule::Below ? "below" : "above", volume.threshold);
        result = naming_errors(input, route, [&] { return uos::convert_volume(volume, options, progress); });
        result.route = "volume";
        result.route_reason = asked ? "" : kind;
    } else if (points) {
        uos::RangeScan scan;
        for (const auto& path : a.inputs) {
            uos::RangeScan part;
            try {
                part = uos::read_point_cloud(path);
            } catch (const uos::Error& e) {
                throw uos::Error(naming(path, e.what()));
            }
            if (!a.quiet) {
                std::fprintf(stderr, "%s: %zu points, %s", path.c_str(), part.size(), describe_views(part).c_str());
                if (part.spacing > 0) std::fprintf(stderr, ", spacing %g", part.spacing);
                std::fprintf(stderr, "\n");
            }
            uos::append_scan(scan, part);
        }
        scan_spacing = scan.spacing;
        if (a.inputs.size() > 1) {
            what.clear();
            for (const auto& path : a.inputs) what += (what.empty() ? "" : ", ") + path;
            if (!a.quiet)
                std::fprintf(stderr, "merged scan: %zu points from %zu files, %s\n", scan.size(), a.inputs.size(),
                             describe_views(scan).c_str());
        }
        mesh_options.route = requested;
        result = naming_errors(what, route, [&] { return uos::convert_scan_route(scan, mesh_options, progress); });
        result.route_reason = asked ? "" : kind;
    } else {
        auto mesh = uos::read_mesh(input);
        if (!a.quiet)
            std::fprintf(stderr, "%s: %zu vertices, %zu triangles\n", input.c_str(), mesh.vertices.size(),
                         mesh.triangles.size());
        std::string auto_reason;
        mesh_options.route = requested;
        if (!asked) {  // the options are judged by the route auto resolves to
            uos::RouteChoice choice;
            try {
                uos::validate_mesh(mesh, "mesh");
                choice = uos::choose_mesh_route(mesh, requested);
            } catch (const uos::Error& e) {
                throw uos::Error(input + ": " + e.what());
            }
            route = uos::route_name(choice.route);
            check_applicable(a, input, route, "auto chose --source " + route + " (" + choice.reason + ")");
            auto_reason = choice.reason;
            mesh_options.route = choice.route;  // chosen once: the topology check is not run again
        }
        result = naming_errors(input, route, [&] { return uos::convert_mesh_route(mesh, mesh_options, progress); });
        if (!asked) result.route_reason = auto_reason;
        route = result.route;
    }
    uos::write_spheres(a.output, result.spheres, a.ascii);
    for (const auto& w : result.warnings) std::fprintf(stderr, "warning: %s: %s\n", what.c_str(), w.c_str());
    if (!a.quiet) {
        double total = 0;
        for (const auto& [stage, s] : result.stage_seconds)
            if (stage.find("(concurrent)") == std::string::npos) total += s;
        std::fprintf(stderr, "route: %s", result.route.c_str());
        if (!result.route_reason.empty())
            std::fprintf(stderr, " (%s%s)", asked ? "" : "auto: ", result.route_reason.c_str());
        std::fprintf(stderr, "\n");
        if (route == "raycast" || route == "scan") {
            const auto& v = result.verification;
            std::fprintf(stderr, "%zu of %zu Delaunay spheres passed the four-dot-product test; verification: %s",
                         result.four_dot_inside, result.delaunay_sphere_count, uos::verification_name(v.method));
            if (v.method == uos::Verification::SightLines || v.method == uos::Verification::Both)
                std::fprintf(stderr, ", %zu removed by sight lines", v.removed_by_sight_lines);
            if (v.method == uos::Verification::ViewRays || v.method == uos::Verification::Both)
                std::fprintf(stderr, ", %zu removed by view rays (delta %g)", v.removed_by_view_rays, v.delta);
            std::fprintf(stderr, "\n");
            if (result.skin_spheres)
                std::fprintf(stderr, "%zu skin spheres added behind points no kept sphere touched\n",
                             result.skin_spheres);
        }
        if (result.shell_voxels)
            std::fprintf(stderr, "sheets (surfaces that bound nothing) became shells %g thick (%zu voxels)\n",
                         result.shell_thickness, result.shell_voxels);
        std::fprintf(stderr, "%zu boundary points -> %zu spheres", result.boundary_point_count,
                     result.spheres.size());
        if (route == "raycast") {
            std::fprintf(stderr, " at ray spacing %g (%zu views)", result.voxel_size, result.view_count);
        } else if (route == "scan") {
            if (scan_spacing > 0)
                std::fprintf(stderr, " at scan spacing %g", scan_spacing);
            else if (result.verification.spacing > 0)
                std::fprintf(stderr, " at estimated point spacing %g", result.verification.spacing);
        } else if (result.voxel_size > 0) {
            std::fprintf(stderr, " at voxel size %g", result.voxel_size);
        }
        if (result.removed_small) std::fprintf(stderr, " (%zu below min radius dropped)", result.removed_small);
        std::fprintf(stderr, " in %.2f s\nwrote %s\n", total, a.output.c_str());
    }
    return 0;
}

struct SimplifyArgs {
    std::string input, output, mesh;
    std::optional<double> sphericity, tolerance;
    std::optional<long long> count;
    std::optional<std::string> fit;  ///< "" (balanced) or "conservative"
    bool keep_redundant = false;
    bool ascii = false;
    bool quiet = false;
};

uos::TriangleMesh read_source_mesh(const std::string& path) {
    try {
        return uos::read_mesh(path);
    } catch (const uos::Error& e) {
        const std::string what = e.what();
        throw uos::Error(what.find(path) == std::string::npos ? path + ": " + what : what);
    }
}

int run_simplify(const SimplifyArgs& a) {
    uos::check_output_path(a.output, uos::OutputKind::Spheres);  // before any work
    uos::check_output_not_input(a.output, {a.input, a.mesh});
    const auto spheres = uos::read_spheres(a.input);
    if (spheres.empty()) throw uos::Error(a.input + ": holds no spheres");
    const auto progress = stderr_progress(a.quiet);
    if (a.fit) {
        if (*a.fit != "" && *a.fit != "conservative")
            throw uos::Error("--fit takes no value or 'conservative', got '" + *a.fit + "'");
        if (!a.count) throw uos::Error("--fit needs --count N");
        if (a.mesh.empty()) throw uos::Error("--fit needs --mesh SOURCE (the mesh the spheres were made from)");
        if (*a.count < 1) throw uos::Error("--count must be at least 1");
        const auto mesh = read_source_mesh(a.mesh);
        uos::FitOptions o;
        o.count = std::size_t(*a.count);
        o.conservative = *a.fit == "conservative";
        uos::FitResult r;
        try {
            r = uos::fit_spheres(mesh, spheres, o, progress);
        } catch (const uos::Cancelled&) {
            throw;
        } catch (const uos::Error& e) {
            throw uos::Error(a.input + " fitted to " + a.mesh + ": " + e.what());
        }
        uos::write_spheres(a.output, r.spheres, a.ascii);
        if (!a.quiet) {
            uos::Vec3 lo, hi;
            uos::mesh_bounds(mesh, lo, hi);
            const double diag = (hi - lo).norm();
            std::fprintf(stderr,
                         "%zu spheres -> %zu fitted%s: Hausdorff %g (%.2f%% of the diagonal), mean %g (%.3f%%)\n"
                         "wrote %s\n",
                         spheres.size(), r.spheres.size(), o.conservative ? " (conservative)" : "",
                         r.distance.hausdorff, 100 * r.distance.hausdorff / diag, r.distance.mean,
                         100 * r.distance.mean / diag, a.output.c_str());
        }
        return 0;
    }
    if (!a.mesh.empty()) throw uos::Error("--mesh is only used with --fit");
    uos::SimplifyOptions o;
    o.remove_redundant = !a.keep_redundant;
    if (a.tolerance) {
        o.mode = uos::SimplifyMode::Tolerance;
        o.value = *a.tolerance;
    } else if (a.count) {
        o.mode = uos::SimplifyMode::Count;
        o.value = double(*a.count);
    } else {
        o.mode = uos::SimplifyMode::Sphericity;
        o.value = a.sphericity.value_or(0.95);
    }
    uos::SimplifyResult r;
    try {
        r = uos::simplify_spheres(spheres, o, progress);
    } catch (const uos::Cancelled&) {
        throw;
    } catch (const uos::Error& e) {
        throw uos::Error(a.input + ": " + e.what());
    }
    uos::write_spheres(a.output, r.spheres, a.ascii);
    if (!a.quiet)
        std::fprintf(stderr,
                     "%zu spheres -> %zu (%zu clusters, %zu redundant removed) at sphericity %g; "
                     "added error at most %g\nwrote %s\n",
                     spheres.size(), r.spheres.size(), r.cluster_count, r.redundant_removed, r.sigma, r.error_bound,
                     a.output.c_str());
    return 0;
}

struct StatsArgs {
    std::string input, mesh;
    int bins = 16;
};

int run_stats(const StatsArgs& a) {
    const auto spheres = uos::read_spheres(a.input);
    uos::UnionMeasures m;
    try {
        m = uos::measure_union(spheres);  // validates the spheres before anything is printed
    } catch (const uos::Error& e) {
        throw uos::Error(a.input + ": " + e.what());
    }
    // Everything against --mesh is measured before anything is printed too: an error is then
    // the command's only output, and it names the file it is about.
    struct AgainstMesh {
        double diag = 0;
        uos::SurfaceDistance d;
        std::string iou;  // the IoU line, or why it was skipped
    };
    std::optional<AgainstMesh> against;
    if (!a.mesh.empty()) {
        if (spheres.empty()) throw uos::Error(a.input + ": holds no spheres to measure against " + a.mesh);
        const auto mesh = read_source_mesh(a.mesh);
        AgainstMesh x;
        try {
            uos::Vec3 lo, hi;
            uos::mesh_bounds(mesh, lo, hi);
            x.diag = (hi - lo).norm();
            x.d = uos::union_mesh_distance(spheres, mesh, 0.0);  // the library's default sampling
            char line[160];
            if (spheres.size() > 20000) {
                x.iou = "volume IoU skipped (over 20000 spheres)";
            } else if (!uos::mesh_topology(mesh).closed) {
                x.iou = "volume IoU skipped (" + a.mesh + " is not closed)";
            } else {
                const auto o = uos::union_mesh_overlap(spheres, mesh);
                std::snprintf(line, sizeof line, "volume IoU %.4f (worst-case error %.3f)", o.iou, o.accuracy);
                x.iou = line;
            }
        } catch (const uos::Error& e) {
            const std::string what = e.what();
            throw uos::Error(what.find(a.mesh) == std::string::npos ? a.mesh + ": " + what : what);
        }
        against = std::move(x);
    }
    std::printf("file:     %s\nspheres:  %zu\n", a.input.c_str(), spheres.size());
    if (spheres.empty()) return 0;
    const auto h = uos::radius_histogram(spheres.radii, a.bins);
    std::printf("radius:   %g .. %g\n", spheres.radii.minCoeff(), spheres.radii.maxCoeff());
    std::uint64_t most = 1;
    for (auto c : h.counts) most = std::max(most, c);
    for (std::size_t b = 0; b < h.counts.size(); ++b)
        std::printf("  [%10.4g, %10.4g) %8llu %s\n", h.edges[b], h.edges[b + 1], (unsigned long long)h.counts[b],
                    std::string(std::size_t(40.0 * double(h.counts[b]) / double(most) + 0.5), '#').c_str());
    std::printf("volume:   %.9g\narea:     %.9g\n(relative accuracy %g)\n", m.volume, m.area, m.relative_accuracy);
    std::printf("centroid: %.9g %.9g %.9g\n", m.centroid.x(), m.centroid.y(), m.centroid.z());
    std::printf("inertia:  %.6g %.6g %.6g\n          %.6g %.6g %.6g\n          %.6g %.6g %.6g\n", m.inertia(0, 0),
                m.inertia(0, 1), m.inertia(0, 2), m.inertia(1, 0), m.inertia(1, 1), m.inertia(1, 2), m.inertia(2, 0),
                m.inertia(2, 1), m.inertia(2, 2));
    if (against) {
        const auto& d = against->d;
        const double diag = against->diag;
        std::printf("against %s (bounding-box diagonal %g; distances sampled at %g):\n", a.mesh.c_str(), diag,
                    d.accuracy);
        std::printf("  Hausdorff %g (%.3f%%): union to mesh %g, mesh to union %g\n", d.hausdorff,
                    100 * d.hausdorff / diag, d.union_to_mesh, d.mesh_to_union);
        std::printf("  mean      %g (%.3f%%)\n", d.mean, 100 * d.mean / diag);
        std::printf("  %s\n", against->iou.c_str());
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"uos: turn meshes and volumes into unions of spheres (V. Ranjan, 1996)."};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("uos ") + uos::version());

    ConvertArgs c;
    // --help lists the library's routes with its own descriptions.
    std::string routes_help = "Routes (--source, default auto):\n";
    for (uos::Route r : uos::all_routes()) {  // "  name      description", wrapped at 96 columns
        std::string line = std::string("  ") + uos::route_name(r);
        line.resize(12, ' ');
        std::string word, text = uos::route_description(r);
        for (std::size_t i = 0; i <= text.size(); ++i) {
            if (i < text.size() && text[i] != ' ') {
                word += text[i];
                continue;
            }
            if (line.size() + 1 + word.size() > 96 && line.find_first_not_of(' ') != std::string::npos &&
                line.size() > 12) {
                routes_help += line + "\n";
                line = std::string(12, ' ');
            }
            line += (line.size() > 12 && line.back() != ' ' ? " " : "") + word;
            word.clear();
        }
        routes_help += line + "\n";
    }
    auto* conv = app.add_subcommand(
        "convert",
        "Convert a mesh (.obj .off .ply .stl; .gltf .glb .fbx .dae .3ds through Assimp, node transforms\n"
        "and units applied, meshes merged), a .vdb grid or range scans (point-cloud PLY files) to a\n"
        "union of spheres and write it as a PLY point cloud with float x y z radius per sphere.\n" +
            routes_help +
            "A .vdb grid always takes the volume route (its own inside test). Point-cloud PLY files\n"
            "(x y z with nx ny nz normals, view_x view_y view_z directions or a 'comment\n"
            "scanner_position X Y Z' header line; 'comment scan_spacing D' gives the sample spacing;\n"
            "several INPUT files, one per scanner position, are merged) take the scan route by\n"
            "default: Delaunay spheres whose four points see their outside are kept, then verified\n"
            "(--verification). With --source winding they take the points' own winding number\n"
            "(each point stands for the area around it; points with view directions only get normals\n"
            "fitted to their neighbours). raycast ray-casts the triangles from --views directions at a ray\n"
            "spacing, then takes the scan route. The summary on stderr names the route taken and why.\n"
            "Options a route does not use are errors (for auto: the route it resolves to).");
    conv->add_option("INPUT", c.inputs,
                     "mesh (.obj .off .ply .stl .gltf .glb .fbx .dae .3ds), .vdb file, or point-cloud PLY file(s) (several only for scans)")
        ->required();
    conv->add_option("-o,--output", c.output, "sphere file to write (.ply)")->required();
    auto* vs = conv->add_option("--voxel-size", c.voxel_size,
                                "volume, winding: voxel size in model units; raycast: the ray spacing");
    conv->add_option("--resolution", c.resolution,
                     "volume, winding: voxels, raycast: rays along the longest bounding-box side (default 128)")
        ->excludes(vs);
    conv->add_option("--min-radius", c.min_radius, "drop spheres smaller than this (default 0)");
    conv->add_option("--grid", c.grid, ".vdb: grid name (default: the first float/double grid)");
    conv->add_option("--threshold", c.threshold,
                     ".vdb: isovalue (default 0 for level sets, 0.5 for fog/density grids)");
    conv->add_option("--inside", c.inside, ".vdb: inside is 'below' or 'above' the threshold "
                                           "(default: below for level sets, above otherwise)")
        ->check(CLI::IsMember({"below", "above"}));
    conv->add_option("--source", c.source,
                     "auto (default), volume, winding, vertices or raycast for meshes (auto: volume for a closed "
                     "mesh, winding otherwise); scan (auto) or winding for point-cloud PLY files; .vdb: volume "
                     "only")
        ->check(CLI::Validator(
            [](std::string& name) -> std::string {
                try {
                    uos::parse_route(name);
                } catch (const uos::Error& e) {
                    return e.what();
                }
                return {};
            },
            "ROUTE"));
    conv->add_option("--views", c.views,
                     "raycast: view directions (default 14; 6, 14, 26 are cube faces, + corners, + edges); "
                     "raycast and scan: view-ray directions for points that have only normals");
    conv->add_option("--shell-thickness", c.shell_thickness,
                     "winding: sheets (surfaces enclosing nothing) become shells this thick; raycast: surfaces "
                     "seen from both sides (sheets, walls seen through holes) become shells this thick "
                     "(default 0 = 2 voxels or 2 x the ray spacing; negative = none: they vanish; winding: at most the "
                     "model's longest side)");
    conv->add_option("--verification", c.verification,
                     "raycast, scan: check of the four-dot-product survivors: 'view-rays', 'sight-lines', "
                     "'both', 'none' or 'auto' (default: sight lines, plus view rays when the spacing is known)")
        ->check(CLI::Validator(
            [](std::string& name) -> std::string {
                try {
                    uos::parse_verification(name);
                } catch (const uos::Error& e) {
                    return e.what();
                }
                return {};
            },
            "METHOD"));
    conv->add_option("--delta", c.delta,
                     "raycast, scan: a view ray's hit needs a point this close (default 0 = 2 x the spacing)");
    conv->add_option("--memory-limit", c.memory_limit_gb,
                     "volume, winding, raycast: refuse a voxel size or ray count estimated to need more memory "
                     "than this, in GB (default 8)");
    conv->add_flag("--ascii", c.ascii, "write an ascii PLY instead of binary little-endian");
    conv->add_flag("-q,--quiet", c.quiet, "no progress on stderr");
    conv->callback([&] {});

    SimplifyArgs sa;
    auto* simp = app.add_subcommand(
        "simplify",
        "Simplify a sphere file. By default sphericity clustering (thesis 4.2.2) then removal of the\n"
        "spheres that add no volume (4.2.3): the result contains the input and reaches at most the\n"
        "printed bound beyond it. Ask by --sphericity S, --tolerance E (absolute, model units) or\n"
        "--count N. With --fit (needs --count and --mesh) the spheres are instead chosen and refined to\n"
        "lie close to the mesh surface (two-sided Hausdorff); --fit conservative keeps the mesh inside.");
    simp->add_option("INPUT", sa.input, "sphere file (.ply with x y z radius)")->required();
    simp->add_option("-o,--output", sa.output, "sphere file to write (.ply)")->required();
    auto* o_s = simp->add_option("--sphericity", sa.sphericity, "sphericity S in (0, 1] (default 0.95)")
        ->check(uos::cli::number_in(0.0, 1.0));
    auto* o_t = simp->add_option("--tolerance", sa.tolerance, "absolute error tolerance E >= 0, model units")
        ->check(uos::cli::non_negative_number())->excludes(o_s);
    simp->add_option("--count", sa.count, "target sphere count N")->excludes(o_s)->excludes(o_t);
    auto* o_fit = simp->add_option("--fit", sa.fit, "fit --count spheres to --mesh; 'conservative': contain the mesh")
        ->expected(0, 1)->excludes(o_s)->excludes(o_t);
    simp->add_option("--mesh", sa.mesh, "the source mesh, for --fit");
    simp->add_flag("--keep-redundant", sa.keep_redundant, "keep the spheres that add no volume")->excludes(o_fit);
    simp->add_flag("--ascii", sa.ascii, "write an ascii PLY instead of binary little-endian");
    simp->add_flag("-q,--quiet", sa.quiet, "no progress on stderr");

    StatsArgs st;
    auto* stats = app.add_subcommand(
        "stats",
        "Print a sphere file's count, radius histogram, union volume, area, centre of mass and inertia\n"
        "(exact, from the power diagram), and with --mesh the two-sided Hausdorff and mean distance to\n"
        "the mesh surface (sampled at 1/500 of its diagonal, coarser for dense sets; the spacing used\n"
        "is printed) and the volume IoU.");
    stats->add_option("INPUT", st.input, "sphere file (.ply with x y z radius)")->required();
    stats->add_option("--mesh", st.mesh, "a mesh to measure the error against");
    stats->add_option("--bins", st.bins, "histogram bins (default 16)")->check(uos::cli::number_in(1, 1000, true));

    uos::cli::MeshArgs me;
    auto* mesh_cmd = uos::cli::add_mesh_command(app, me);
    uos::cli::RobotArgs ro;
    auto* robot_cmd = uos::cli::add_robot_command(app, ro);
    auto* batch_cmd = uos::cli::add_batch_command(app);
    uos::cli::MatchArgs ma, mo;
    const auto [match_cmd, morph_cmd] = uos::cli::add_match_commands(app, ma, mo);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        // One line, as every other error: what is wrong and where the help is.
        std::string where = "uos", what = e.what();
        for (const auto* sub : app.get_subcommands()) where += " " + sub->get_name();
        if (app.get_subcommands().empty() && argc > 1 && argv[1][0] != '-')
            what = "unknown command '" + std::string(argv[1]) + "'";
        std::replace(what.begin(), what.end(), '\n', ' ');
        std::fprintf(stderr, "uos: error: %s (see %s --help)\n", what.c_str(), where.c_str());
        return 2;
    }
    try {
        if (conv->parsed()) return run_convert(c);
        if (simp->parsed()) return run_simplify(sa);
        if (stats->parsed()) return run_stats(st);
        if (mesh_cmd->parsed()) return uos::cli::run_mesh(me);
        if (robot_cmd->parsed()) return uos::cli::run_robot(ro, stderr_progress(ro.quiet));
        if (batch_cmd->parsed()) return uos::cli::run_batch(batch_cmd->remaining());
        if (match_cmd->parsed()) return uos::cli::run_match(ma);
        if (morph_cmd->parsed()) return uos::cli::run_morph(mo);
    } catch (const uos::Cancelled&) {
        std::fprintf(stderr, "uos: cancelled\n");
        return 130;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "uos: error: out of memory; use a larger --voxel-size\n");
        return 1;
    } catch (const std::length_error&) {
        // A size no vector can hold: the standard library's own text would say nothing useful.
        std::fprintf(stderr, "uos: error: the work would need more memory than can be addressed; "
                             "use a larger --voxel-size or check the input's counts and coordinates\n");
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "uos: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
