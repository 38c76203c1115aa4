// Per-link conservative sphere fits of a robot within one budget.
#include "uos/convert/robot_spheres.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "surface/grid_surface.h"
#include "convert/model_scale.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/convert/fit_spheres.h"
#include "uos/io/mesh_io.h"
#include "uos/core/mesh_topology.h"
#include "uos/convert/internal/primitive_meshes.h"
#include "uos/convert/internal/winding_number_solid.h"

namespace uos {
namespace {

/// One geometry's mesh in its own frame (before its origin).
TriangleMesh geometry_mesh(const LinkGeometry& g, int segments) {
    switch (g.kind) {
        case GeometryKind::Box: return box_mesh(g.size);
        case GeometryKind::Cylinder: return cylinder_mesh(g.radius, g.length, segments);
        case GeometryKind::Sphere: return sphere_mesh(g.radius, segments);
        case GeometryKind::Capsule: return capsule_mesh(g.radius, g.length, segments);
        case GeometryKind::Mesh: break;
    }
    TriangleMesh m;
    try {
        m = read_mesh(g.mesh_path);
    } catch (const Cancelled&) {
        throw;
    } catch (const Error& e) {
        const std::string what = e.what();
        throw Error(what.find(g.mesh_path) == std::string::npos ? g.mesh_path + ": " + what : what);
    }
    for (auto& v : m.vertices) v = v.cwiseProduct(g.scale);
    // A mirroring scale turns the faces inside out.
    if (g.scale.prod() < 0)
        for (auto& t : m.triangles) std::swap(t[1], t[2]);
    return m;
}

void append(TriangleMesh& to, const TriangleMesh& part) {
    const auto base = static_cast<std::uint32_t>(to.vertices.size());
    to.vertices.insert(to.vertices.end(), part.vertices.begin(), part.vertices.end());
    for (const auto& t : part.triangles) to.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

/// The closed surface of @p mesh's solid: where its winding number exceeds 1/2, which is the
/// union of overlapping closed parts and closes open ones (winding_number_solid.h), meshed by
/// OpenVDB at voxels of 1 / (2 resolution) of the longest side, one voxel outside it.
TriangleMesh solid_surface(const TriangleMesh& mesh, int resolution, const Progress& progress) {
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const double voxel = (hi - lo).maxCoeff() / (2.0 * std::max(resolution, 16));
    const auto scale = detail::ModelScale::for_voxel(voxel);
    WindingSolidOptions wo;
    wo.voxel_size = voxel / scale.factor;
    const WindingSolid solid = winding_number_solid(scale.identity() ? mesh : scale.mesh(mesh), wo, progress);
    // One voxel out: the meshing cuts the parts' edges and corners by up to about that, and
    // the spheres must still hold the parts themselves.
    TriangleMesh surface = grid_surface(*solid.grid, wo.voxel_size, 0.0);
    if (!scale.identity())
        for (auto& v : surface.vertices) v = v * scale.factor + scale.origin;
    return surface;
}

}  // namespace

TriangleMesh link_mesh(const RobotLink& link, int segments) {
    TriangleMesh out;
    for (const auto& g : link.geometries) {
        TriangleMesh m;
        try {
            m = geometry_mesh(g, segments);
        } catch (const Cancelled&) {
            throw;
        } catch (const Error& e) {
            throw Error("link '" + link.name + "': " + e.what());
        }
        for (auto& v : m.vertices) v = g.origin * v;
        append(out, m);
    }
    return out;
}

std::vector<std::size_t> split_budget(const std::vector<std::string>& names, const std::vector<double>& areas,
                                      std::size_t budget, const std::map<std::string, std::size_t>& overrides) {
    if (names.size() != areas.size()) throw Error("split_budget: " + std::to_string(names.size()) + " names but " +
                                                  std::to_string(areas.size()) + " areas");
    const std::size_t n = names.size();
    std::vector<std::size_t> counts(n, 0);
    std::vector<char> fixed(n, 0);
    std::size_t taken = 0;
    for (const auto& [name, count] : overrides) {
        const auto it = std::find(names.begin(), names.end(), name);
        if (it == names.end()) {
            std::string known;
            for (const auto& k : names) known += (known.empty() ? "" : ", ") + k;
            throw Error("link budget for '" + name + "': no such link with geometry (links: " + known + ")");
        }
        if (count == 0) throw Error("link budget for '" + name + "': must be at least 1");
        const auto i = std::size_t(it - names.begin());
        counts[i] = count;
        fixed[i] = 1;
        taken += count;
    }
    if (taken > budget)
        throw Error("the link budgets sum to " + std::to_string(taken) + ", more than the budget of " +
                    std::to_string(budget));
    std::size_t left = budget - taken;
    std::size_t open = std::size_t(std::count(fixed.begin(), fixed.end(), 0));
    if (open == 0 && left > 0)
        throw Error("the link budgets name every link and sum to " + std::to_string(taken) + ", not the budget of " +
                    std::to_string(budget));
    if (left < open)
        throw Error("a budget of " + std::to_string(budget) + " is too small: " +
                    (taken ? "the link budgets take " + std::to_string(taken) + " and the " : "the ") +
                    std::to_string(open) + (taken ? " other" : "") +
                    " links with geometry need at least one sphere each");
    for (std::size_t i = 0; i < n; ++i)
        if (!fixed[i] && !(std::isfinite(areas[i]) && areas[i] > 0))
            throw Error("link '" + names[i] + "': its geometry has no surface area");
    // Links whose share is below one get one and leave the sharing.
    for (bool again = true; again && open > 0;) {
        again = false;
        double sum = 0;
        for (std::size_t i = 0; i < n; ++i)
            if (!fixed[i]) sum += areas[i];
        for (std::size_t i = 0; i < n; ++i)
            if (!fixed[i] && double(left) * areas[i] / sum < 1.0) {
                counts[i] = 1;
                fixed[i] = 1;
                --left;
                --open;
                again = true;
            }
    }
    if (open == 0) return counts;
    // Largest remainder over the rest; every share is at least 1 here, so is every floor.
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (!fixed[i]) sum += areas[i];
    std::vector<std::pair<double, std::size_t>> remainders;
    std::size_t given = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (!fixed[i]) {
            const double share = double(left) * areas[i] / sum;
            counts[i] = std::max<std::size_t>(1, std::size_t(std::floor(share)));
            given += counts[i];
            remainders.push_back({share - std::floor(share), i});
        }
    std::stable_sort(remainders.begin(), remainders.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    // Rounding can leave the floors a little over or under: settle by the remainders' order.
    for (std::size_t k = 0; given < left; k = (k + 1) % remainders.size(), ++given) ++counts[remainders[k].second];
    for (std::size_t k = remainders.size(); given > left;) {
        k = (k + remainders.size() - 1) % remainders.size();
        if (counts[remainders[k].second] > 1) {
            --counts[remainders[k].second];
            --given;
        }
    }
    return counts;
}

std::vector<LinkSpheres> robot_spheres(const RobotModel& robot, const RobotSphereOptions& options,
                                       const Progress& progress) {
    if (options.resolution < 4) throw Error("robot: the resolution must be at least 4");
    const std::string robot_name = robot.path.empty() ? robot.name : robot.path;
    // The overrides before reading any mesh: a wrong name is reported at once.
    for (const auto& entry : options.overrides) {
        const std::string& name = entry.first;  // not a structured binding: lambdas cannot capture those (clang)
        const auto it = std::find_if(robot.links.begin(), robot.links.end(),
                                     [&](const RobotLink& l) { return l.name == name; });
        if (it == robot.links.end() || it->geometries.empty())
            throw Error("link budget for '" + name + "': " +
                        (it == robot.links.end() ? "no such link in " + robot_name : "the link has no geometry"));
    }
    // The tree and the meshes next: a bad budget or file is reported before any fit.
    std::vector<LinkSpheres> out(robot.links.size());
    std::vector<TriangleMesh> meshes(robot.links.size());
    std::vector<std::string> names;
    std::vector<double> areas;
    std::vector<std::size_t> fitted;  // indices of the links with geometry
    for (std::size_t i = 0; i < robot.links.size(); ++i) {
        const RobotLink& link = robot.links[i];
        LinkSpheres& ls = out[i];
        ls.name = link.name;
        if (const RobotJoint* j = robot.parent_joint(link.name)) {
            ls.parent = j->parent;
            ls.origin = j->origin;
            ls.joint = j->name;
            ls.joint_kind = j->kind;
            ls.axis = j->axis;
            ls.lower = j->lower;
            ls.upper = j->upper;
        }
        if (link.geometries.empty()) continue;
        try {
            meshes[i] = link_mesh(link, options.segments);
            validate_mesh(meshes[i], "link '" + link.name + "'");
            require_area(meshes[i], "link '" + link.name + "'");
        } catch (const Cancelled&) {
            throw;
        } catch (const Error& e) {
            throw Error(robot.path.empty() ? e.what() : robot.path + ": " + e.what());
        }
        Vec3 lo, hi;
        mesh_bounds(meshes[i], lo, hi);
        ls.diagonal = (hi - lo).norm();
        names.push_back(link.name);
        areas.push_back(mesh_area(meshes[i]));
        fitted.push_back(i);
    }
    if (fitted.empty()) throw Error(robot_name + ": no link has geometry");
    std::vector<std::size_t> counts;
    try {
        counts = split_budget(names, areas, options.budget, options.overrides);
    } catch (const Error& e) {
        throw Error(robot_name + ": " + e.what());
    }

    for (std::size_t k = 0; k < fitted.size(); ++k) {
        const std::size_t i = fitted[k];
        const RobotLink& link = robot.links[i];
        LinkSpheres& ls = out[i];
        const std::string what = "link '" + link.name + "'";
        // An equal part of the whole per link; the steps' stages carry the link's name.
        const Progress link_part = progress.part(k, fitted.size());
        const Progress step = link_part.named(link.name);
        const auto t0 = std::chrono::steady_clock::now();
        try {
            // fit_spheres needs one closed surface whose closest face says inside or outside:
            // several parts (which may overlap) or an open mesh become the surface of their solid.
            TriangleMesh mesh = meshes[i];
            if (link.geometries.size() > 1 || !mesh_topology(mesh).closed)
                mesh = solid_surface(mesh, options.resolution, step.slice(0.0, 0.2));
            ConvertOptions co;
            co.resolution = options.resolution;
            SphereSet dense;
            // More candidates than spheres: finer, twice at most, when the count needs it.
            for (int attempt = 0; attempt < 3; ++attempt, co.resolution *= 2) {
                dense = convert_mesh(mesh, co, step.slice(0.2, 0.5)).spheres;
                if (dense.size() >= 2 * counts[k]) break;
            }
            if (dense.size() < counts[k])
                throw Error("its share of the budget, " + std::to_string(counts[k]) + " spheres, is more than the " +
                            std::to_string(dense.size()) + " candidate spheres it has at resolution " +
                            std::to_string(co.resolution / 2) + " (4 x --resolution, the finest tried): "
                            "give a smaller --budget or --link-budget for it, or a higher --resolution");
            FitOptions fo;
            fo.count = counts[k];
            fo.conservative = true;
            fo.measure = false;  // LinkSpheres keeps the conservative step's figures, not FitResult::distance
            FitResult r = fit_spheres(mesh, dense, fo, step.slice(0.5, 1.0));
            ls.spheres = std::move(r.spheres);
            ls.worst_gap = r.worst_gap;
            ls.worst_protrusion = r.worst_protrusion;
            ls.cover_certified = r.cover_certified;
        } catch (const Cancelled&) {
            throw;
        } catch (const Error& e) {
            throw Error((robot.path.empty() ? "" : robot.path + ": ") + what + ": " + e.what());
        }
        ls.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        link_part.report("link " + link.name, 1.0);
    }
    return out;
}

}  // namespace uos
