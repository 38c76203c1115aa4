// `uos robot`.
#include "robot_command.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>

#include "option_checks.h"
#include "uos/core/error.h"
#include "uos/core/output_path.h"
#include "uos/io/link_sphere_files.h"
#include "uos/io/robot_model.h"
#include "uos/convert/robot_spheres.h"

namespace uos::cli {
namespace {

/// NAME=N pairs; N a whole number >= 1.
std::map<std::string, std::size_t> parse_link_budgets(const std::vector<std::string>& items) {
    std::map<std::string, std::size_t> out;
    for (const auto& item : items) {
        const auto eq = item.rfind('=');
        const std::string name = eq == std::string::npos ? "" : item.substr(0, eq);
        const std::string number = eq == std::string::npos ? "" : item.substr(eq + 1);
        const bool digits = !number.empty() && number.size() < 10 &&
                            std::all_of(number.begin(), number.end(), [](unsigned char c) { return std::isdigit(c); });
        if (name.empty() || !digits || std::stoll(number) < 1)
            throw Error("--link-budget '" + item + "': expected LINK=N with N a whole number >= 1");
        if (!out.emplace(name, std::size_t(std::stoll(number))).second)
            throw Error("--link-budget: link '" + name + "' is given twice");
    }
    return out;
}

/// "0.00123 m (1.2%)" of @p value against @p diagonal; rounding noise (below 1e-9 of the
/// diagonal) shows as 0.
std::string with_percent(double value, double diagonal) {
    if (std::abs(value) < 1e-9 * diagonal) value = 0;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g m (%.2f%%)", value, diagonal > 0 ? 100.0 * value / diagonal : 0.0);
    return buf;
}

void print_summary(const std::vector<LinkSpheres>& links) {
    std::size_t width = 5;
    for (const auto& l : links) width = std::max(width, l.name.size());
    const int w = int(width);
    std::printf("%-*s  %7s  %-20s  %-20s  %-9s  %8s\n", w, "link", "spheres", "worst gap", "worst protrusion", "cover",
                "seconds");
    std::size_t total = 0;
    double seconds = 0, worst_gap = 0, worst_protrusion = 0;
    bool certified = true;
    for (const auto& l : links) {
        if (l.spheres.empty()) {
            std::printf("%-*s  %7s  (no geometry)\n", w, l.name.c_str(), "-");
            continue;
        }
        std::printf("%-*s  %7zu  %-20s  %-20s  %-9s  %8.2f\n", w, l.name.c_str(), l.spheres.size(),
                    with_percent(l.worst_gap, l.diagonal).c_str(), with_percent(l.worst_protrusion, l.diagonal).c_str(),
                    l.cover_certified ? "certified" : "sampled", l.seconds);
        total += l.spheres.size();
        seconds += l.seconds;
        worst_gap = std::max(worst_gap, std::abs(l.worst_gap) < 1e-9 * l.diagonal ? 0.0 : l.worst_gap);
        worst_protrusion = std::max(worst_protrusion, l.worst_protrusion);
        certified = certified && l.cover_certified;
    }
    char gap[32], protrusion[32];
    std::snprintf(gap, sizeof gap, "%.3g m", worst_gap);
    std::snprintf(protrusion, sizeof protrusion, "%.3g m", worst_protrusion);
    std::printf("%-*s  %7zu  %-20s  %-20s  %-9s  %8.2f\n", w, "total", total, gap, protrusion,
                certified ? "certified" : "sampled", seconds);
}

}  // namespace

CLI::App* add_robot_command(CLI::App& app, RobotArgs& a) {
    auto* cmd = app.add_subcommand(
        "robot",
        "Fit conservative spheres to every link of a robot (URDF): each link's collision geometry\n"
        "(its visual geometry when it has none; meshes, boxes, cylinders, spheres and capsules) in\n"
        "the link's own frame, the union containing it. --budget N spheres are shared by the links\n"
        "with geometry in proportion to their surface area (at least one each) after the\n"
        "--link-budget links take theirs. Outputs by extension: .urdf (the source URDF with each\n"
        "link's collisions replaced by its spheres), .yaml/.yml (cuRobo collision_spheres),\n"
        "MuJoCo .xml/.mjcf, .json. A per-link table goes to stdout: spheres, the worst gap (how far\n"
        "the link's solid may reach outside its spheres) and worst protrusion (how far the spheres\n"
        "reach outside the solid), in metres and % of the link's bounding-box diagonal, and the\n"
        "cover: 'certified' when the fit proved the union holds the solid, else 'sampled'.");
    cmd->add_option("URDF", a.input, "the robot (.urdf); package:// meshes are looked for upwards and in "
                                     "$ROS_PACKAGE_PATH")
        ->required();
    // One value per -o (repeat it): "-o a.urdf robot.urdf" must not take the URDF as an output.
    cmd->add_option("-o,--output", a.outputs, "sphere file to write (.urdf .yaml .yml .xml .mjcf .json); repeat for more")
        ->required()
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--budget", a.budget, "total spheres over all links with geometry")->required();
    cmd->add_option("--link-budget", a.link_budgets, "LINK=N: N spheres for LINK, taken from the budget first; repeat for more")
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--resolution", a.resolution,
                    "dense spheres: voxels along a link's longest side (default 64; doubled, twice at most, "
                    "for a link whose count needs more candidates)")
        ->check(uos::cli::number_in(4, 4096, true));
    cmd->add_flag("-q,--quiet", a.quiet, "no table on stdout, no progress on stderr");
    return cmd;
}

int run_robot(const RobotArgs& a, const Progress& progress) {
    for (std::size_t k = 0; k < a.outputs.size(); ++k) {  // before any work
        check_link_spheres_path(a.outputs[k]);
        check_output_not_input(a.outputs[k], {a.input});
        for (std::size_t j = 0; j < k; ++j)
            if (a.outputs[j] == a.outputs[k]) throw Error(a.outputs[k] + ": given twice with -o");
    }
    if (a.budget < 1) throw Error("--budget must be at least 1");
    RobotSphereOptions o;
    o.budget = std::size_t(a.budget);
    o.overrides = parse_link_budgets(a.link_budgets);
    if (a.resolution) o.resolution = *a.resolution;
    const RobotModel robot = read_robot(a.input);
    const auto links = robot_spheres(robot, o, progress);
    for (const auto& out : a.outputs) write_link_spheres(out, links, robot.name, robot.source);
    if (!a.quiet) {
        print_summary(links);
        for (const auto& out : a.outputs) std::printf("wrote %s\n", out.c_str());
    }
    return 0;
}

}  // namespace uos::cli
