// uos: the command-line tool over the union-of-spheres library.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "match_commands.h"
#include "mesh_command.h"
#include "uos/convert.h"
#include "uos/error.h"
#include "uos/mesh_io.h"
#include "uos/mesh_topology.h"
#include "uos/fit_spheres.h"
#include "uos/radius_histogram.h"
#include "uos/simplify.h"
#include "uos/surface_distance.h"
#include "uos/union_measures.h"
#include "uos/volume_overlap.h"
#include "uos/sphere_io.h"
#include "uos/volume_grid.h"

namespace {

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

/// Progress on stderr: one line per stage, when it ends.
uos::Progress stderr_progress(bool quiet) {
    if (quiet) return {};
    auto start = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    return uos::Progress([start](const std::string& stage, double fraction) {
        if (fraction >= 1.0) {
            const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - *start).count();
            std::fprintf(stderr, "  %-20s done  (%.2f s)\n", stage.c_str(), s);
        }
        return true;
    });
}

struct ConvertArgs {
    std::string input, output;
    std::optional<double> voxel_size;
    std::optional<int> resolution;
    double min_radius = 0.0;
    std::string grid;
    std::optional<double> threshold;
    std::string inside;
    std::string source = "volume";
    double memory_limit_gb = 8.0;
    bool ascii = false;
    bool quiet = false;
};

int run_convert(const ConvertArgs& a) {
    uos::ConvertOptions options;
    options.min_radius = a.min_radius;
    options.memory_limit_gb = a.memory_limit_gb;
    if (a.voxel_size) {
        if (!(*a.voxel_size > 0)) throw uos::Error("--voxel-size must be positive");
        options.voxel_size = *a.voxel_size;
    }
    if (a.resolution) options.resolution = *a.resolution;
    const auto progress = stderr_progress(a.quiet);
    const std::string ext = lower_extension(a.input);
    uos::ConvertResult result;
    if (ext == ".vdb") {
        if (a.source != "volume") throw uos::Error(a.input + ": a .vdb file takes --source volume only");
        if (a.voxel_size || a.resolution)
            throw uos::Error(a.input + ": --voxel-size and --resolution are for meshes; a grid has its own voxels");
        auto grid = uos::read_vdb_grid(a.input, a.grid);
        uos::VolumeGrid volume = uos::default_volume(grid);
        if (a.threshold) volume.threshold = static_cast<float>(*a.threshold);
        if (a.inside == "below") volume.rule = uos::InsideRule::Below;
        if (a.inside == "above") volume.rule = uos::InsideRule::Above;
        if (!a.quiet)
            std::fprintf(stderr, "%s: grid '%s', inside %s %g\n", a.input.c_str(), grid->getName().c_str(),
                         volume.rule == uos::InsideRule::Below ? "below" : "above", volume.threshold);
        try {
            result = uos::convert_volume(volume, options, progress);
        } catch (const uos::Cancelled&) {
            throw;
        } catch (const uos::Error& e) {
            throw uos::Error(a.input + ": " + e.what());
        }
    } else {
        if (!a.grid.empty() || a.threshold || !a.inside.empty())
            throw uos::Error(a.input + ": --grid, --threshold and --inside are for .vdb files");
        auto mesh = uos::read_mesh(a.input);
        if (!a.quiet)
            std::fprintf(stderr, "%s: %zu vertices, %zu triangles\n", a.input.c_str(), mesh.vertices.size(),
                         mesh.triangles.size());
        try {
            result = a.source == "vertices" ? uos::convert_mesh_vertices(mesh, options, progress)
                                            : uos::convert_mesh(mesh, options, progress);
        } catch (const uos::Cancelled&) {
            throw;
        } catch (const uos::Error& e) {
            throw uos::Error(a.input + ": " + e.what());
        }
    }
    uos::write_spheres(a.output, result.spheres, a.ascii);
    for (const auto& w : result.warnings) std::fprintf(stderr, "warning: %s: %s\n", a.input.c_str(), w.c_str());
    if (!a.quiet) {
        double total = 0;
        for (const auto& [stage, s] : result.stage_seconds)
            if (stage.find("(concurrent)") == std::string::npos) total += s;
        std::fprintf(stderr, "%zu boundary points -> %zu spheres", result.boundary_point_count,
                     result.spheres.size());
        if (result.voxel_size > 0) std::fprintf(stderr, " at voxel size %g", result.voxel_size);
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
    if (!a.mesh.empty()) {
        const auto mesh = read_source_mesh(a.mesh);
        uos::Vec3 lo, hi;
        uos::mesh_bounds(mesh, lo, hi);
        const double diag = (hi - lo).norm();
        const auto d =
            uos::union_mesh_distance(spheres, mesh, uos::default_distance_spacing(spheres, mesh), diag / 500.0);
        std::printf("against %s (bounding-box diagonal %g; distances sampled at %g):\n", a.mesh.c_str(), diag,
                    d.accuracy);
        std::printf("  Hausdorff %g (%.3f%%): union to mesh %g, mesh to union %g\n", d.hausdorff,
                    100 * d.hausdorff / diag, d.union_to_mesh, d.mesh_to_union);
        std::printf("  mean      %g (%.3f%%)\n", d.mean, 100 * d.mean / diag);
        if (spheres.size() > 20000) {
            std::printf("  volume IoU skipped (over 20000 spheres)\n");
        } else if (!uos::mesh_topology(mesh).closed) {
            std::printf("  volume IoU skipped (%s is not closed)\n", a.mesh.c_str());
        } else {
            const auto o = uos::union_mesh_overlap(spheres, mesh);
            std::printf("  volume IoU %.4f (worst-case error %.3f)\n", o.iou, o.accuracy);
        }
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"uos: turn meshes and volumes into unions of spheres (V. Ranjan, 1996)."};
    app.require_subcommand(1);
    app.set_version_flag("--version", "uos 0.1.0");

    ConvertArgs c;
    auto* conv = app.add_subcommand(
        "convert",
        "Convert a mesh (.obj .off .ply .stl) or a .vdb grid to a union of spheres and write it as a PLY\n"
        "point cloud with float x y z radius per sphere. Meshes become a narrow-band level set first\n"
        "(--source volume, the default) or use their vertices and normals (--source vertices).");
    conv->add_option("INPUT", c.input, "mesh (.obj .off .ply .stl) or .vdb file")->required();
    conv->add_option("-o,--output", c.output, "sphere file to write (.ply)")->required();
    auto* vs = conv->add_option("--voxel-size", c.voxel_size, "mesh voxel size in model units");
    conv->add_option("--resolution", c.resolution,
                     "mesh voxels along the longest bounding-box side (default 128)")->excludes(vs);
    conv->add_option("--min-radius", c.min_radius, "drop spheres smaller than this (default 0)");
    conv->add_option("--grid", c.grid, ".vdb: grid name (default: the first float/double grid)");
    conv->add_option("--threshold", c.threshold,
                     ".vdb: isovalue (default 0 for level sets, 0.5 for fog/density grids)");
    conv->add_option("--inside", c.inside, ".vdb: inside is 'below' or 'above' the threshold "
                                           "(default: below for level sets, above otherwise)")
        ->check(CLI::IsMember({"below", "above"}));
    conv->add_option("--source", c.source, "mesh route: 'volume' (level set, default) or 'vertices' (thesis 3.5)")
        ->check(CLI::IsMember({"volume", "vertices"}));
    conv->add_option("--memory-limit", c.memory_limit_gb,
                     "refuse a voxel size estimated to need more memory than this, in GB (default 8)");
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
        ->check(CLI::Range(0.0, 1.0));
    auto* o_t = simp->add_option("--tolerance", sa.tolerance, "absolute error tolerance E >= 0, model units")
        ->check(CLI::NonNegativeNumber)->excludes(o_s);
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
    stats->add_option("--bins", st.bins, "histogram bins (default 16)")->check(CLI::Range(1, 1000));

    uos::cli::MeshArgs me;
    auto* mesh_cmd = uos::cli::add_mesh_command(app, me);
    uos::cli::MatchArgs ma, mo;
    const auto [match_cmd, morph_cmd] = uos::cli::add_match_commands(app, ma, mo);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        if (conv->parsed()) return run_convert(c);
        if (simp->parsed()) return run_simplify(sa);
        if (stats->parsed()) return run_stats(st);
        if (mesh_cmd->parsed()) return uos::cli::run_mesh(me);
        if (match_cmd->parsed()) return uos::cli::run_match(ma);
        if (morph_cmd->parsed()) return uos::cli::run_morph(mo);
    } catch (const uos::Cancelled&) {
        std::fprintf(stderr, "uos: cancelled\n");
        return 130;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "uos: error: out of memory; use a larger --voxel-size\n");
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "uos: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
