#include "uos/io/link_sphere_files.h"

#include <tinyxml.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "core/file_replace.h"
#include "uos/core/error.h"
#include "uos/core/output_path.h"

namespace uos {
namespace {

/// The shortest text that reads back as the same double ("0.1", "1e-05", "-2"; -0 as "0").
std::string num(double x) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, x == 0.0 ? 0.0 : x);
    return std::string(buf, r.ptr);
}

/// num() as a YAML 1.1 float: PyYAML (which cuRobo reads with) takes "1e-05" and "2" for a
/// string and an int, so the mantissa always gets a point ("1.0e-05", "2.0").
std::string yaml_num(double x) {
    std::string s = num(x);
    if (s.find('.') != std::string::npos) return s;
    const std::size_t e = s.find('e');
    return e == std::string::npos ? s + ".0" : s.insert(e, ".0");
}

std::string vec_text(const Eigen::Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

const char* joint_type_name(JointKind k) {
    switch (k) {
        case JointKind::Fixed: return "fixed";
        case JointKind::Revolute: return "revolute";
        case JointKind::Continuous: return "continuous";
        case JointKind::Prismatic: return "prismatic";
        case JointKind::Floating: return "floating";
        case JointKind::Planar: return "planar";
    }
    return "fixed";
}

bool has_axis(JointKind k) {
    return k == JointKind::Revolute || k == JointKind::Continuous || k == JointKind::Prismatic ||
           k == JointKind::Planar;
}
bool has_limits(JointKind k) { return k == JointKind::Revolute || k == JointKind::Prismatic; }

/// The links checked (the rules of the header) and arranged as a tree.
struct Tree {
    std::vector<int> parent;                ///< index of each link's parent, -1 for a root
    std::vector<std::vector<int>> children; ///< in the links' order
    std::vector<int> order;                 ///< depth first from the roots, parents before children
    std::vector<int> roots;                 ///< in the links' order
    std::vector<std::string> joint;         ///< each link's joint name (given, else "LINK_joint")
};

Tree check_links(const std::string& path, const std::vector<LinkSpheres>& links) {
    if (links.empty()) throw Error(path + ": there are no links to write");
    const std::size_t n = links.size();
    Tree t;
    std::map<std::string, int> index;
    for (std::size_t i = 0; i < n; ++i) {
        const LinkSpheres& l = links[i];
        if (l.name.empty()) throw Error(path + ": link " + std::to_string(i) + " has no name");
        const std::string who = path + ": link '" + l.name + "'";
        if (!index.emplace(l.name, int(i)).second) throw Error(path + ": two links are named '" + l.name + "'");
        validate_spheres(l.spheres, who);
        const Eigen::Matrix3d r = l.origin.linear();
        if (!l.origin.matrix().allFinite()) throw Error(who + ": its origin is not finite");
        if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 || r.determinant() <= 0)
            throw Error(who + ": its origin is not a rotation and a translation (scaled, sheared or mirrored)");
        if (!l.parent.empty() && has_axis(l.joint_kind) && (!l.axis.allFinite() || l.axis.norm() == 0.0))
            throw Error(who + ": its joint axis is zero or not finite");
        if (!l.parent.empty() && has_limits(l.joint_kind)) {
            if (!std::isfinite(l.lower) || !std::isfinite(l.upper))
                throw Error(who + ": its joint limits are not finite");
            if (l.lower > l.upper)
                throw Error(who + ": its joint's lower limit " + num(l.lower) + " exceeds the upper " + num(l.upper));
        }
    }
    t.parent.assign(n, -1);
    t.children.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const LinkSpheres& l = links[i];
        if (l.parent.empty()) {
            t.roots.push_back(int(i));
            continue;
        }
        const auto p = index.find(l.parent);
        if (p == index.end())
            throw Error(path + ": link '" + l.name + "': its parent '" + l.parent + "' is not one of the links");
        if (p->second == int(i)) throw Error(path + ": link '" + l.name + "' is its own parent");
        t.parent[i] = p->second;
        t.children[std::size_t(p->second)].push_back(int(i));
    }
    // Every link reached from a root is in the tree; the others are on a cycle or below one.
    std::vector<char> reached(n, 0);
    std::vector<int> stack(t.roots.rbegin(), t.roots.rend());
    while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        reached[std::size_t(i)] = 1;
        t.order.push_back(i);
        const auto& c = t.children[std::size_t(i)];
        stack.insert(stack.end(), c.rbegin(), c.rend());
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (reached[i]) continue;
        int k = int(i);  // walk up n steps: then k is on the cycle
        for (std::size_t s = 0; s < n; ++s) k = t.parent[std::size_t(k)];
        std::string names = "'" + links[std::size_t(k)].name + "'";
        int j = k;
        do {
            j = t.parent[std::size_t(j)];
            names += " -> '" + links[std::size_t(j)].name + "'";
        } while (j != k);
        throw Error(path + ": the parents of the links form a cycle (each the parent of the one before): " + names);
    }
    std::set<std::string> joints;
    t.joint.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        t.joint[i] = links[i].joint.empty() ? links[i].name + "_joint" : links[i].joint;
        if (i != std::size_t(t.roots.front()) && !joints.insert(t.joint[i]).second)
            throw Error(path + ": two joints are named '" + t.joint[i] + "'");
    }
    return t;
}

/// URDF's roll-pitch-yaw of @p r (r = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Vector3d rpy(const Eigen::Matrix3d& r) {
    const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
    if (std::abs(r(2, 0)) < 1.0 - 1e-12) return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
    return {0.0, pitch, std::atan2(-r(0, 1), r(1, 1))};  // gimbal lock: the roll folds into the yaw
}

TiXmlElement* add(TiXmlNode* parent, const char* name) {
    return parent->LinkEndChild(new TiXmlElement(name))->ToElement();
}

TiXmlElement* add_with_name(TiXmlNode* parent, const char* element, const std::string& name) {
    TiXmlElement* e = add(parent, element);
    e->SetAttribute("name", name);
    return e;
}

void add_origin(TiXmlElement* e, const Eigen::Isometry3d& x) {
    TiXmlElement* o = add(e, "origin");
    o->SetAttribute("xyz", vec_text(x.translation()));
    o->SetAttribute("rpy", vec_text(rpy(x.linear())));
}

void add_sphere_collisions(TiXmlElement* link, const SphereSet& s) {
    for (std::size_t k = 0; k < s.size(); ++k) {
        TiXmlElement* c = add(link, "collision");
        c->SetAttribute("name", "sphere_" + std::to_string(k));
        TiXmlElement* o = add(c, "origin");
        o->SetAttribute("xyz", vec_text(s.centers.row(Eigen::Index(k)).transpose()));
        o->SetAttribute("rpy", "0 0 0");
        add(add(c, "geometry"), "sphere")->SetAttribute("radius", num(s.radii[Eigen::Index(k)]));
    }
}

std::string xml_text(const TiXmlDocument& doc) {
    TiXmlPrinter printer;
    printer.SetIndent("  ");
    doc.Accept(&printer);
    return printer.Str();
}

void write_text(const std::string& path, OutputKind kind, const std::string& text) {
    detail::replace_file(path, kind, [&](std::ostream& os) { return static_cast<bool>(os << text); });
}

std::string urdf_from_source(const std::string& path, const std::vector<LinkSpheres>& links, const std::string& source) {
    TiXmlDocument doc;
    doc.Parse(source.c_str(), nullptr, TIXML_ENCODING_UTF8);
    if (doc.Error())
        throw Error(path + ": the source URDF is not XML: " + doc.ErrorDesc() + " (line " +
                    std::to_string(doc.ErrorRow()) + ")");
    TiXmlElement* robot = doc.RootElement();
    if (robot == nullptr || robot->ValueStr() != "robot")
        throw Error(path + ": the source URDF's root element is not <robot>");
    std::map<std::string, TiXmlElement*> by_name;
    for (TiXmlElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link"))
        if (const char* name = e->Attribute("name")) by_name.emplace(name, e);
    for (const LinkSpheres& l : links) {
        const auto it = by_name.find(l.name);
        if (it == by_name.end()) throw Error(path + ": link '" + l.name + "' is not in the source URDF");
        TiXmlElement* link = it->second;
        for (TiXmlElement* c = link->FirstChildElement("collision"); c;) {
            TiXmlElement* next = c->NextSiblingElement("collision");
            link->RemoveChild(c);
            c = next;
        }
        add_sphere_collisions(link, l.spheres);
    }
    return xml_text(doc);
}

std::string new_urdf(const std::vector<LinkSpheres>& links, const Tree& t, const std::string& robot_name) {
    TiXmlDocument doc;
    doc.LinkEndChild(new TiXmlDeclaration("1.0", "", ""));
    TiXmlElement* robot = add(&doc, "robot");
    robot->SetAttribute("name", robot_name.empty() ? std::string("spheres") : robot_name);
    const int root = t.roots.front();
    for (int i : t.order)
        add_sphere_collisions(add_with_name(robot, "link", links[std::size_t(i)].name), links[std::size_t(i)].spheres);
    const Eigen::Isometry3d root_inverse = links[std::size_t(root)].origin.inverse();
    for (int i : t.order) {
        if (i == root) continue;
        const LinkSpheres& l = links[std::size_t(i)];
        const bool extra_root = t.parent[std::size_t(i)] < 0;
        const JointKind kind = extra_root ? JointKind::Fixed : l.joint_kind;
        TiXmlElement* j = add(robot, "joint");
        j->SetAttribute("name", t.joint[std::size_t(i)]);
        j->SetAttribute("type", joint_type_name(kind));
        add(j, "parent")->SetAttribute("link", extra_root ? links[std::size_t(root)].name : l.parent);
        add(j, "child")->SetAttribute("link", l.name);
        add_origin(j, extra_root ? Eigen::Isometry3d(root_inverse * l.origin) : l.origin);
        if (has_axis(kind)) add(j, "axis")->SetAttribute("xyz", vec_text(l.axis.normalized()));
        if (has_limits(kind)) {
            TiXmlElement* lim = add(j, "limit");
            lim->SetAttribute("lower", num(l.lower));
            lim->SetAttribute("upper", num(l.upper));
            lim->SetAttribute("effort", "0");
            lim->SetAttribute("velocity", "0");
        }
    }
    return xml_text(doc);
}

void add_mjcf_joint(TiXmlElement* body, const std::string& name, const char* type, const Eigen::Vector3d* axis,
                    const double* range) {
    TiXmlElement* j = add(body, "joint");
    j->SetAttribute("name", name);
    j->SetAttribute("type", type);
    if (axis) j->SetAttribute("axis", vec_text(*axis));
    if (range) {
        j->SetAttribute("limited", "true");
        j->SetAttribute("range", num(range[0]) + " " + num(range[1]));
    } else if (axis) {
        j->SetAttribute("limited", "false");
    }
}

void add_mjcf_joints(TiXmlElement* body, const LinkSpheres& l, const std::string& name) {
    const Eigen::Vector3d a = has_axis(l.joint_kind) ? Eigen::Vector3d(l.axis.normalized()) : Eigen::Vector3d::UnitX();
    const double range[2] = {l.lower, l.upper};
    switch (l.joint_kind) {
        case JointKind::Fixed: return;
        case JointKind::Revolute: add_mjcf_joint(body, name, "hinge", &a, range); return;
        case JointKind::Continuous: add_mjcf_joint(body, name, "hinge", &a, nullptr); return;
        case JointKind::Prismatic: add_mjcf_joint(body, name, "slide", &a, range); return;
        case JointKind::Planar: {  // MJCF has no planar joint: slides in the plane, a hinge about its normal
            const Eigen::Vector3d u = a.unitOrthogonal(), v = a.cross(u);
            add_mjcf_joint(body, name + "_u", "slide", &u, nullptr);
            add_mjcf_joint(body, name + "_v", "slide", &v, nullptr);
            add_mjcf_joint(body, name + "_rot", "hinge", &a, nullptr);
            return;
        }
        case JointKind::Floating: {  // a free joint is allowed only in top-level bodies; this is anywhere
            const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
            add_mjcf_joint(body, name + "_x", "slide", &x, nullptr);
            add_mjcf_joint(body, name + "_y", "slide", &y, nullptr);
            add_mjcf_joint(body, name + "_z", "slide", &z, nullptr);
            add_mjcf_joint(body, name + "_rot", "ball", nullptr, nullptr);
            return;
        }
    }
}

std::string new_mjcf(const std::vector<LinkSpheres>& links, const Tree& t, const std::string& model_name) {
    TiXmlDocument doc;
    TiXmlElement* mujoco = add(&doc, "mujoco");
    mujoco->SetAttribute("model", model_name.empty() ? std::string("spheres") : model_name);
    TiXmlElement* compiler = add(mujoco, "compiler");
    compiler->SetAttribute("angle", "radian");
    // A moving body without spheres has no mass; MuJoCo refuses that unless bounded.
    compiler->SetAttribute("boundmass", "1e-06");
    compiler->SetAttribute("boundinertia", "1e-12");
    TiXmlElement* world = add(mujoco, "worldbody");
    std::vector<TiXmlElement*> body(links.size(), nullptr);
    for (int i : t.order) {  // parents come first
        const LinkSpheres& l = links[std::size_t(i)];
        const int p = t.parent[std::size_t(i)];
        TiXmlElement* b = add(p < 0 ? world : body[std::size_t(p)], "body");
        body[std::size_t(i)] = b;
        b->SetAttribute("name", l.name);
        b->SetAttribute("pos", vec_text(l.origin.translation()));
        const Eigen::Quaterniond q = Eigen::Quaterniond(l.origin.linear()).normalized();
        b->SetAttribute("quat", num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z()));
        if (p >= 0) add_mjcf_joints(b, l, t.joint[std::size_t(i)]);
        for (std::size_t k = 0; k < l.spheres.size(); ++k) {
            TiXmlElement* g = add(b, "geom");
            g->SetAttribute("type", "sphere");
            g->SetAttribute("pos", vec_text(l.spheres.centers.row(Eigen::Index(k)).transpose()));
            g->SetAttribute("size", num(l.spheres.radii[Eigen::Index(k)]));
        }
    }
    return xml_text(doc);
}

/// A name YAML would read as something other than that string (a number, true, null, ...)
/// or that needs quoting anyway.
bool needs_quotes(const std::string& s) {
    if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return true;
    for (char c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return true;
    std::string lower(s);
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    static const std::set<std::string> words{"y", "n", "yes", "no", "true", "false", "on", "off", "null"};
    return words.count(lower) > 0;
}

std::string curobo_yaml(const std::string& path, const std::vector<LinkSpheres>& links) {
    YAML::Emitter out;
    out << YAML::Comment("collision spheres (link frame): center [x, y, z], radius; written by uos");
    out << YAML::BeginMap << YAML::Key << "collision_spheres" << YAML::Value << YAML::BeginMap;
    for (const LinkSpheres& l : links) {
        if (l.spheres.empty()) continue;
        out << YAML::Key;
        if (needs_quotes(l.name)) out << YAML::DoubleQuoted;
        out << l.name << YAML::Value << YAML::BeginSeq;
        for (std::size_t k = 0; k < l.spheres.size(); ++k) {
            const auto c = l.spheres.centers.row(Eigen::Index(k));
            // Numbers as their shortest round-trip text (yaml-cpp's own would print 17 digits).
            out << YAML::BeginMap << YAML::Key << "center" << YAML::Value << YAML::Flow << YAML::BeginSeq
                << yaml_num(c(0)) << yaml_num(c(1)) << yaml_num(c(2)) << YAML::EndSeq << YAML::Key << "radius"
                << YAML::Value << yaml_num(l.spheres.radii[Eigen::Index(k)]) << YAML::EndMap;
        }
        out << YAML::EndSeq;
    }
    out << YAML::EndMap << YAML::EndMap;
    if (!out.good()) throw Error(path + ": cannot write the YAML: " + out.GetLastError());
    return std::string(out.c_str()) + "\n";
}

std::string link_json(const std::vector<LinkSpheres>& links) {
    using Json = nlohmann::ordered_json;
    // Indented by hand: nlohmann's indented dump puts every number on a line of its own, so
    // each field and each sphere is one compact line here.
    std::string text = "{\n  \"links\": [";
    for (std::size_t i = 0; i < links.size(); ++i) {
        const LinkSpheres& l = links[i];
        Json j;
        j["name"] = l.name;
        j["parent"] = l.parent.empty() ? Json(nullptr) : Json(l.parent);
        Json rows = Json::array();
        for (int r = 0; r < 4; ++r) {
            Json row = Json::array();
            for (int c = 0; c < 4; ++c) row.push_back(l.origin.matrix()(r, c));
            rows.push_back(row);
        }
        j["origin"] = rows;
        j["joint"] = l.parent.empty() ? Json(nullptr) : Json(l.joint.empty() ? l.name + "_joint" : l.joint);
        j["joint_type"] = joint_type_name(l.parent.empty() ? JointKind::Fixed : l.joint_kind);
        j["axis"] = {l.axis.x(), l.axis.y(), l.axis.z()};
        j["lower"] = l.lower;
        j["upper"] = l.upper;
        j["worst_gap"] = l.worst_gap;  // not finite: null
        j["worst_protrusion"] = l.worst_protrusion;
        j["diagonal"] = l.diagonal;
        j["seconds"] = l.seconds;
        text += i == 0 ? "\n    {" : ",\n    {";
        for (const auto& [key, value] : j.items()) text += "\n      " + Json(key).dump() + ": " + value.dump() + ",";
        text += "\n      \"spheres\": [";
        for (std::size_t k = 0; k < l.spheres.size(); ++k) {
            const auto c = l.spheres.centers.row(Eigen::Index(k));
            const Json sphere = {{"center", {c(0), c(1), c(2)}}, {"radius", l.spheres.radii[Eigen::Index(k)]}};
            text += (k == 0 ? "\n        " : ",\n        ") + sphere.dump();
        }
        text += l.spheres.empty() ? "]\n    }" : "\n      ]\n    }";
    }
    return text + "\n  ]\n}\n";
}

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

OutputKind kind_for(const std::string& path) {
    const std::string ext = lower_extension(path);
    for (OutputKind k : {OutputKind::Urdf, OutputKind::Yaml, OutputKind::Mjcf, OutputKind::Json}) {
        const auto& exts = output_extensions(k);
        if (std::find(exts.begin(), exts.end(), ext) != exts.end()) return k;
    }
    const std::string must = "a sphere-set file must end in .urdf (URDF), .yaml or .yml (cuRobo), .xml or .mjcf "
                             "(MuJoCo) or .json";
    if (path.empty()) throw Error("no output file given (the path of the sphere-set file is empty)");
    if (ext.empty()) throw Error(path + ": the file name has no extension; " + must);
    throw Error(path + ": unknown extension \"" + std::filesystem::path(path).extension().string() + "\"; " + must);
}

}  // namespace

void write_urdf_spheres(const std::string& path, const std::vector<LinkSpheres>& links,
                        const std::string& robot_name, const std::string& source_urdf) {
    const Tree t = check_links(path, links);
    write_text(path, OutputKind::Urdf,
               source_urdf.empty() ? new_urdf(links, t, robot_name) : urdf_from_source(path, links, source_urdf));
}

void write_curobo_yaml(const std::string& path, const std::vector<LinkSpheres>& links) {
    check_links(path, links);
    write_text(path, OutputKind::Yaml, curobo_yaml(path, links));
}

void write_mjcf(const std::string& path, const std::vector<LinkSpheres>& links, const std::string& model_name) {
    const Tree t = check_links(path, links);
    write_text(path, OutputKind::Mjcf, new_mjcf(links, t, model_name));
}

void write_link_spheres_json(const std::string& path, const std::vector<LinkSpheres>& links) {
    check_links(path, links);
    write_text(path, OutputKind::Json, link_json(links));
}

void write_link_spheres(const std::string& path, const std::vector<LinkSpheres>& links, const std::string& name,
                        const std::string& source_urdf) {
    switch (kind_for(path)) {
        case OutputKind::Urdf: write_urdf_spheres(path, links, name, source_urdf); return;
        case OutputKind::Yaml: write_curobo_yaml(path, links); return;
        case OutputKind::Mjcf: write_mjcf(path, links, name); return;
        default: write_link_spheres_json(path, links); return;
    }
}

void check_link_spheres_path(const std::string& path) { check_output_path(path, kind_for(path)); }

}  // namespace uos
