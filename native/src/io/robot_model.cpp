// URDF reading through urdfdom, with capsules (which urdfdom does not know) passed through as
// cylinders and turned back afterwards.
#include "uos/io/robot_model.h"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <tuple>

#include "uos/core/error.h"

namespace fs = std::filesystem;

namespace uos {
namespace {

/// urdfdom reports why it failed only through console_bridge's log: collect the errors
/// while parsing (and keep them off the terminal).
class ErrorCollector : public console_bridge::OutputHandler {
public:
    void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
        if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors.push_back(text);
    }
    std::vector<std::string> errors;
};

/// A capsule's place: (link, collision rather than visual, index among the link's elements of that kind).
using CapsuleKey = std::tuple<std::string, bool, int>;
struct Capsule {
    double radius = 0.0, length = 0.0;
};

/// The value of @p name on @p e: its attribute, else the text of a child element (Gazebo's form).
bool capsule_value(const TiXmlElement* e, const char* name, double& value) {
    const char* text = e->Attribute(name);
    if (!text) {
        const TiXmlElement* child = e->FirstChildElement(name);
        text = child ? child->GetText() : nullptr;
    }
    if (!text) return false;
    char* end = nullptr;
    value = std::strtod(text, &end);
    while (end && std::isspace(static_cast<unsigned char>(*end))) ++end;
    return end && *end == '\0' && end != text;
}

/// Rewrite every <capsule> of @p robot's links as a <cylinder> of the same radius and length
/// and say where they were; also list the link names in file order.
std::map<CapsuleKey, Capsule> rewrite_capsules(TiXmlElement* robot, const std::string& what,
                                               std::vector<std::string>& link_order) {
    std::map<CapsuleKey, Capsule> capsules;
    for (TiXmlElement* link = robot->FirstChildElement("link"); link; link = link->NextSiblingElement("link")) {
        const char* name = link->Attribute("name");
        if (!name) continue;  // urdfdom reports it
        link_order.emplace_back(name);
        for (const bool collision : {true, false}) {
            int index = 0;
            for (TiXmlElement* el = link->FirstChildElement(collision ? "collision" : "visual"); el;
                 el = el->NextSiblingElement(collision ? "collision" : "visual"), ++index) {
                TiXmlElement* geometry = el->FirstChildElement("geometry");
                TiXmlElement* capsule = geometry ? geometry->FirstChildElement("capsule") : nullptr;
                if (!capsule) continue;
                Capsule c;
                if (!capsule_value(capsule, "radius", c.radius) || !(std::isfinite(c.radius) && c.radius > 0))
                    throw Error(what + ": link '" + name + "': a capsule needs a positive radius");
                if (!capsule_value(capsule, "length", c.length) || !(std::isfinite(c.length) && c.length >= 0))
                    throw Error(what + ": link '" + name + "': a capsule needs a length >= 0");
                TiXmlElement cylinder("cylinder");
                cylinder.SetDoubleAttribute("radius", c.radius);
                cylinder.SetDoubleAttribute("length", c.length);
                geometry->ReplaceChild(capsule, cylinder);
                capsules[{name, collision, index}] = c;
            }
        }
    }
    return capsules;
}

urdf::ModelInterfaceSharedPtr parse_with_urdfdom(const std::string& text, const std::string& what) {
    // console_bridge's handler is global: one parse at a time.
    static std::mutex mutex;
    std::lock_guard<std::mutex> lock(mutex);
    ErrorCollector collector;
    console_bridge::useOutputHandler(&collector);
    urdf::ModelInterfaceSharedPtr model;
    std::string thrown;
    try {
        model = urdf::parseURDF(text);
    } catch (const std::exception& e) {
        thrown = e.what();
    }
    console_bridge::restorePreviousOutputHandler();
    // urdfdom logs an element it cannot read (a box size "abc", an unknown shape) and may
    // return the model without it: a link would lose its geometry without a word.
    if (model && collector.errors.empty()) return model;
    std::string why = thrown;
    for (const auto& e : collector.errors) why += (why.empty() ? "" : "; ") + e;
    throw Error(what + ": not a valid URDF" + (why.empty() ? "" : ": " + why));
}

Eigen::Isometry3d to_isometry(const urdf::Pose& p) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
    t.translation() = Vec3(p.position.x, p.position.y, p.position.z);
    return t;
}

LinkGeometry to_geometry(const urdf::Geometry& g, const urdf::Pose& origin, const Capsule* capsule,
                         const std::string& link, const std::string& base_dir, const std::string& what) {
    LinkGeometry out;
    out.origin = to_isometry(origin);
    switch (g.type) {
        case urdf::Geometry::BOX: {
            const auto& b = static_cast<const urdf::Box&>(g);
            out.kind = GeometryKind::Box;
            out.size = Vec3(b.dim.x, b.dim.y, b.dim.z);
            break;
        }
        case urdf::Geometry::CYLINDER: {
            const auto& c = static_cast<const urdf::Cylinder&>(g);
            out.kind = capsule ? GeometryKind::Capsule : GeometryKind::Cylinder;
            out.radius = c.radius;
            out.length = c.length;
            break;
        }
        case urdf::Geometry::SPHERE:
            out.kind = GeometryKind::Sphere;
            out.radius = static_cast<const urdf::Sphere&>(g).radius;
            break;
        case urdf::Geometry::MESH: {
            const auto& m = static_cast<const urdf::Mesh&>(g);
            out.kind = GeometryKind::Mesh;
            out.filename = m.filename;
            out.scale = Vec3(m.scale.x, m.scale.y, m.scale.z);
            out.mesh_path = resolve_mesh_filename(m.filename, base_dir);
            std::error_code ec;
            if (out.mesh_path.empty() || !fs::is_regular_file(out.mesh_path, ec))
                throw Error(what + ": link '" + link + "': mesh '" + m.filename + "' not found" +
                            (out.mesh_path.empty() ? " (no package folder found upwards of the URDF or in "
                                                     "$ROS_PACKAGE_PATH)"
                                                   : " (looked for " + out.mesh_path + ")"));
            break;
        }
    }
    return out;
}

JointKind to_kind(int type, const std::string& joint, const std::string& what) {
    switch (type) {
        case urdf::Joint::REVOLUTE: return JointKind::Revolute;
        case urdf::Joint::CONTINUOUS: return JointKind::Continuous;
        case urdf::Joint::PRISMATIC: return JointKind::Prismatic;
        case urdf::Joint::FLOATING: return JointKind::Floating;
        case urdf::Joint::PLANAR: return JointKind::Planar;
        case urdf::Joint::FIXED: return JointKind::Fixed;
        default: throw Error(what + ": joint '" + joint + "' has an unknown type");
    }
}

}  // namespace

const RobotJoint* RobotModel::parent_joint(const std::string& link) const {
    for (const auto& j : joints)
        if (j.child == link) return &j;
    return nullptr;
}

std::string resolve_mesh_filename(const std::string& filename, const std::string& base_dir) {
    static const std::string package = "package://", file = "file://";
    if (filename.compare(0, file.size(), file) == 0) {
        const fs::path p = filename.substr(file.size());
        return (p.is_absolute() ? p : fs::path(base_dir) / p).lexically_normal().string();
    }
    if (filename.compare(0, package.size(), package) != 0)
        return (fs::path(base_dir) / filename).lexically_normal().string();
    const std::string rest = filename.substr(package.size());
    const auto slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    const std::string inside = slash == std::string::npos ? "" : rest.substr(slash + 1);
    std::error_code ec;
    // A folder named NAME: the package itself, or beside it.
    auto in = [&](const fs::path& dir) -> std::string {
        if (dir.filename() == name && fs::is_directory(dir, ec)) return (dir / inside).lexically_normal().string();
        if (fs::is_directory(dir / name, ec)) return (dir / name / inside).lexically_normal().string();
        return "";
    };
    for (fs::path dir = fs::absolute(base_dir.empty() ? "." : base_dir, ec).lexically_normal();;
         dir = dir.parent_path()) {
        if (auto found = in(dir); !found.empty()) return found;
        if (dir == dir.parent_path()) break;
    }
    if (const char* paths = std::getenv("ROS_PACKAGE_PATH")) {
        std::stringstream list(paths);
        for (std::string entry; std::getline(list, entry, ':');)
            if (!entry.empty())
                if (auto found = in(fs::path(entry).lexically_normal()); !found.empty()) return found;
    }
    return "";
}

RobotModel parse_robot(const std::string& urdf, const std::string& base_dir, const std::string& what) {
    TiXmlDocument doc;
    doc.Parse(urdf.c_str());
    if (doc.Error())
        throw Error(what + ": not a valid URDF: " + doc.ErrorDesc() + " (line " + std::to_string(doc.ErrorRow()) + ")");
    TiXmlElement* robot = doc.FirstChildElement("robot");
    if (!robot) throw Error(what + ": not a valid URDF: no <robot> element");
    std::vector<std::string> order;
    const auto capsules = rewrite_capsules(robot, what, order);
    std::string text;
    text << doc;
    const auto model = parse_with_urdfdom(text, what);

    RobotModel out;
    out.name = model->getName();
    out.source = urdf;
    std::map<std::string, std::size_t> file_index;
    for (std::size_t i = 0; i < order.size(); ++i) file_index.emplace(order[i], i);
    // Depth first from the root, siblings in file order.
    std::vector<urdf::LinkConstSharedPtr> stack{model->getRoot()};
    while (!stack.empty()) {
        const auto link = stack.back();
        stack.pop_back();
        RobotLink rl;
        rl.name = link->name;
        rl.from_visual = link->collision_array.empty();
        const std::size_t n = rl.from_visual ? link->visual_array.size() : link->collision_array.size();
        for (std::size_t i = 0; i < n; ++i) {
            const urdf::GeometrySharedPtr g = rl.from_visual ? link->visual_array[i]->geometry
                                                             : link->collision_array[i]->geometry;
            const urdf::Pose& pose = rl.from_visual ? link->visual_array[i]->origin : link->collision_array[i]->origin;
            if (!g) continue;
            const auto c = capsules.find({rl.name, !rl.from_visual, int(i)});
            rl.geometries.push_back(
                to_geometry(*g, pose, c == capsules.end() ? nullptr : &c->second, rl.name, base_dir, what));
            if (c != capsules.end()) {  // urdfdom's cylinder holds what we wrote; the capsule's own values
                rl.geometries.back().radius = c->second.radius;
                rl.geometries.back().length = c->second.length;
            }
        }
        if (const auto j = link->parent_joint) {
            RobotJoint rj;
            rj.name = j->name;
            rj.parent = j->parent_link_name;
            rj.child = j->child_link_name;
            rj.origin = to_isometry(j->parent_to_joint_origin_transform);
            rj.kind = to_kind(j->type, j->name, what);
            const Vec3 axis(j->axis.x, j->axis.y, j->axis.z);
            if (axis.norm() > 0) rj.axis = axis.normalized();
            if (j->limits) {
                rj.lower = j->limits->lower;
                rj.upper = j->limits->upper;
            }
            out.joints.push_back(rj);
        }
        out.links.push_back(std::move(rl));
        std::vector<urdf::LinkSharedPtr> children = link->child_links;
        std::sort(children.begin(), children.end(), [&](const auto& a, const auto& b) {
            return file_index[a->name] > file_index[b->name];  // the stack pops the first one first
        });
        for (const auto& c : children) stack.push_back(c);
    }
    return out;
}

RobotModel read_robot(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::error_code ec;
    if (!in || fs::is_directory(path, ec)) throw Error(path + ": cannot read the URDF file (missing or unreadable)");
    std::stringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error(path + ": cannot read the URDF file");
    RobotModel model = parse_robot(text.str(), fs::path(path).parent_path().string(), path);
    model.path = path;
    return model;
}

}  // namespace uos
