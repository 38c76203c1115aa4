// The sphere-set files of a kinematic tree, read back with the libraries planners and
// simulators use: yaml-cpp (cuRobo's YAML), nlohmann (JSON), urdfdom (URDF), tinyxml (MJCF).
#include <gtest/gtest.h>
#include <tinyxml.h>
#include <unistd.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "uos/core/error.h"
#include "uos/io/link_sphere_files.h"

using namespace uos;
namespace fs = std::filesystem;

namespace {

/// A fresh folder per test, removed afterwards.
class LinkSphereFiles : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() / ("uos_link_sphere_files_" + std::to_string(::getpid()) + "_" + info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string file(const std::string& name) const { return (dir_ / name).string(); }
    fs::path dir_;
};

std::string read_text(const std::string& path) {
    std::ifstream is(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::string& text) {
    std::ofstream os(path, std::ios::binary);
    os << text;
}

Eigen::Isometry3d pose(const Eigen::Vector3d& t, double angle, const Eigen::Vector3d& axis) {
    Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
    x.translate(t);
    x.rotate(Eigen::AngleAxisd(angle, axis.normalized()));
    return x;
}

/// base (root, placed in the world) -> arm (revolute about z, limited) -> tool (fixed, no spheres).
std::vector<LinkSpheres> small_tree() {
    std::vector<LinkSpheres> links(3);
    links[0].name = "base";
    links[0].origin = pose({0.5, -0.25, 1.0}, 0.3, {1, 2, 3});
    links[0].spheres = make_sphere_set({{0.1, 0.2, 1.0 / 3.0}, {-1e-7, 0, 2.5}}, {0.05, 1.0 / 7.0});
    links[0].worst_gap = 0.001;
    links[0].worst_protrusion = 0.002;
    links[0].diagonal = 1.25;
    links[1].name = "arm";
    links[1].parent = "base";
    links[1].joint = "shoulder";
    links[1].joint_kind = JointKind::Revolute;
    links[1].axis = {0, 0, 1};
    links[1].lower = -1.5;
    links[1].upper = 2.0;
    links[1].origin = pose({0, 0.1, 0.3}, 1.2, {0, 1, 0.5});
    links[1].spheres =
        make_sphere_set({{0.0, 0.0, 0.1}, {std::sqrt(2.0), -0.3, 0.7}, {1e-3, 2e-3, 3e-3}}, {0.1, std::sqrt(3.0) / 10, 0.02});
    links[2].name = "tool";
    links[2].parent = "arm";
    links[2].origin = pose({0.2, 0, 0}, -2.0, {1, 0, 0});
    return links;
}

void expect_close(double got, double want) { EXPECT_NEAR(got, want, 1e-12 * std::max(1.0, std::abs(want))); }

void expect_same_pose(const Eigen::Isometry3d& got, const Eigen::Isometry3d& want) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) EXPECT_NEAR(got.matrix()(r, c), want.matrix()(r, c), 1e-12) << r << "," << c;
}

Eigen::Isometry3d to_isometry(const urdf::Pose& p) {
    Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
    x.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    x.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
    return x;
}

/// Each sphere of @p link in @p want as a collision sphere of @p got (names sphere_K, in order).
void expect_collision_spheres(const urdf::LinkConstSharedPtr& got, const LinkSpheres& want) {
    ASSERT_TRUE(got) << want.name;
    ASSERT_EQ(got->collision_array.size(), want.spheres.size()) << want.name;
    for (std::size_t k = 0; k < want.spheres.size(); ++k) {
        const auto& c = got->collision_array[k];
        EXPECT_EQ(c->name, "sphere_" + std::to_string(k));
        ASSERT_EQ(c->geometry->type, urdf::Geometry::SPHERE);
        expect_close(std::static_pointer_cast<urdf::Sphere>(c->geometry)->radius, want.spheres.radii[Eigen::Index(k)]);
        expect_close(c->origin.position.x, want.spheres.centers(Eigen::Index(k), 0));
        expect_close(c->origin.position.y, want.spheres.centers(Eigen::Index(k), 1));
        expect_close(c->origin.position.z, want.spheres.centers(Eigen::Index(k), 2));
    }
}

std::vector<double> numbers(const char* text) {
    std::istringstream is(text ? text : "");
    std::vector<double> v;
    for (double x; is >> x;) v.push_back(x);
    return v;
}

}  // namespace

TEST_F(LinkSphereFiles, CuroboYamlRoundTrip) {
    const auto links = small_tree();
    const std::string path = file("robot.yml");
    write_curobo_yaml(path, links);
    const YAML::Node root = YAML::LoadFile(path);
    const YAML::Node spheres = root["collision_spheres"];
    ASSERT_TRUE(spheres.IsMap());
    EXPECT_EQ(spheres.size(), 2u);  // the tool has no spheres
    EXPECT_FALSE(spheres["tool"]);
    for (int i = 0; i < 2; ++i) {
        const auto& l = links[std::size_t(i)];
        const YAML::Node list = spheres[l.name];
        ASSERT_TRUE(list.IsSequence());
        ASSERT_EQ(list.size(), l.spheres.size());
        for (std::size_t k = 0; k < l.spheres.size(); ++k) {
            const auto center = list[k]["center"].as<std::vector<double>>();
            ASSERT_EQ(center.size(), 3u);
            for (int d = 0; d < 3; ++d) EXPECT_EQ(center[std::size_t(d)], l.spheres.centers(Eigen::Index(k), d));
            EXPECT_EQ(list[k]["radius"].as<double>(), l.spheres.radii[Eigen::Index(k)]);
        }
    }
    const std::string text = read_text(path);
    EXPECT_NE(text.find("center: [0.1, 0.2, 0.3333333333333333]"), std::string::npos) << text;
    EXPECT_NE(text.find("center: [-1.0e-07, 0.0, 2.5]"), std::string::npos) << text;  // floats to PyYAML too
}

TEST_F(LinkSphereFiles, CuroboYamlQuotesNamesYamlWouldRetype) {
    std::vector<LinkSpheres> links(2);
    links[0].name = "true";
    links[1].name = "1.5";
    for (auto& l : links) l.spheres = make_sphere_set({{0, 0, 0}}, {1});
    const std::string path = file("odd.yaml");
    write_curobo_yaml(path, links);
    const std::string text = read_text(path);
    EXPECT_NE(text.find("\"true\":"), std::string::npos) << text;
    EXPECT_NE(text.find("\"1.5\":"), std::string::npos) << text;
    EXPECT_TRUE(YAML::LoadFile(path)["collision_spheres"]["1.5"].IsSequence());
}

TEST_F(LinkSphereFiles, JsonRoundTrip) {
    const auto links = small_tree();
    const std::string path = file("robot.json");
    write_link_spheres_json(path, links);
    std::ifstream is(path);
    const nlohmann::json j = nlohmann::json::parse(is);
    ASSERT_EQ(j["links"].size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& l = links[i];
        const auto& o = j["links"][i];
        EXPECT_EQ(o["name"], l.name);
        if (l.parent.empty()) EXPECT_TRUE(o["parent"].is_null());
        else EXPECT_EQ(o["parent"], l.parent);
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) EXPECT_EQ(o["origin"][r][c].get<double>(), l.origin.matrix()(r, c));
        ASSERT_EQ(o["spheres"].size(), l.spheres.size());
        for (std::size_t k = 0; k < l.spheres.size(); ++k) {
            for (int d = 0; d < 3; ++d)
                EXPECT_EQ(o["spheres"][k]["center"][d].get<double>(), l.spheres.centers(Eigen::Index(k), d));
            EXPECT_EQ(o["spheres"][k]["radius"].get<double>(), l.spheres.radii[Eigen::Index(k)]);
        }
        EXPECT_EQ(o["worst_gap"].get<double>(), l.worst_gap);
        EXPECT_EQ(o["worst_protrusion"].get<double>(), l.worst_protrusion);
        EXPECT_EQ(o["diagonal"].get<double>(), l.diagonal);
    }
    EXPECT_EQ(j["links"][1]["joint"], "shoulder");
    EXPECT_EQ(j["links"][1]["joint_type"], "revolute");
    EXPECT_EQ(j["links"][1]["lower"].get<double>(), -1.5);
    EXPECT_EQ(j["links"][1]["upper"].get<double>(), 2.0);
    EXPECT_EQ(j["links"][2]["joint_type"], "fixed");
}

TEST_F(LinkSphereFiles, NewUrdfParsesWithUrdfdom) {
    const auto links = small_tree();
    const std::string path = file("robot.urdf");
    write_urdf_spheres(path, links, "my_robot");
    const auto model = urdf::parseURDF(read_text(path));
    ASSERT_TRUE(model) << read_text(path);
    EXPECT_EQ(model->getName(), "my_robot");
    EXPECT_EQ(model->getRoot()->name, "base");
    for (const auto& l : links) expect_collision_spheres(model->getLink(l.name), l);

    const auto shoulder = model->getJoint("shoulder");
    ASSERT_TRUE(shoulder);
    EXPECT_EQ(shoulder->type, urdf::Joint::REVOLUTE);
    EXPECT_EQ(shoulder->parent_link_name, "base");
    EXPECT_EQ(shoulder->child_link_name, "arm");
    expect_same_pose(to_isometry(shoulder->parent_to_joint_origin_transform), links[1].origin);
    EXPECT_EQ(shoulder->axis.z, 1.0);
    ASSERT_TRUE(shoulder->limits);
    EXPECT_EQ(shoulder->limits->lower, -1.5);
    EXPECT_EQ(shoulder->limits->upper, 2.0);

    const auto tool = model->getJoint("tool_joint");
    ASSERT_TRUE(tool);
    EXPECT_EQ(tool->type, urdf::Joint::FIXED);
    EXPECT_EQ(tool->parent_link_name, "arm");
    expect_same_pose(to_isometry(tool->parent_to_joint_origin_transform), links[2].origin);
}

TEST_F(LinkSphereFiles, NewUrdfHangsFurtherRootsFromTheFirst) {
    auto links = small_tree();
    LinkSpheres loose;
    loose.name = "loose";
    loose.origin = pose({3, 2, 1}, 0.7, {0, 0, 1});
    loose.spheres = make_sphere_set({{0, 0, 0}}, {0.5});
    links.push_back(loose);
    const std::string path = file("two_roots.urdf");
    write_urdf_spheres(path, links, "r");
    const auto model = urdf::parseURDF(read_text(path));
    ASSERT_TRUE(model);
    const auto joint = model->getJoint("loose_joint");
    ASSERT_TRUE(joint);
    EXPECT_EQ(joint->type, urdf::Joint::FIXED);
    EXPECT_EQ(joint->parent_link_name, "base");
    expect_same_pose(to_isometry(joint->parent_to_joint_origin_transform), links[0].origin.inverse() * loose.origin);
}

TEST_F(LinkSphereFiles, SourceUrdfKeepsEverythingButCollisions) {
    const std::string source = R"(<?xml version="1.0"?>
<robot name="src">
  <!-- a comment -->
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="base">
    <visual><geometry><box size="1 2 3"/></geometry><material name="blue"/></visual>
    <collision><geometry><box size="1 2 3"/></geometry></collision>
    <collision><geometry><cylinder radius="1" length="2"/></geometry></collision>
    <inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <link name="arm">
    <visual><origin xyz="0 0 0.5"/><geometry><mesh filename="package://x/arm.stl"/></geometry></visual>
  </link>
  <link name="tool"><collision><geometry><sphere radius="9"/></geometry></collision></link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 1" rpy="0 0 0.5"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <joint name="wrist" type="fixed"><parent link="arm"/><child link="tool"/></joint>
  <gazebo reference="arm"><material>Gazebo/Blue</material></gazebo>
</robot>
)";
    const auto links = small_tree();
    const std::string path = file("spheres.urdf");
    write_urdf_spheres(path, links, "ignored", source);
    const std::string text = read_text(path);
    const auto model = urdf::parseURDF(text);
    ASSERT_TRUE(model) << text;
    EXPECT_EQ(model->getName(), "src");
    for (const auto& l : links) expect_collision_spheres(model->getLink(l.name), l);
    const auto base = model->getLink("base");
    ASSERT_TRUE(base->visual);
    EXPECT_EQ(base->visual->geometry->type, urdf::Geometry::BOX);
    ASSERT_TRUE(base->inertial);
    EXPECT_EQ(base->inertial->mass, 2.0);
    ASSERT_TRUE(model->getLink("arm")->visual);
    EXPECT_EQ(model->getLink("arm")->visual->geometry->type, urdf::Geometry::MESH);
    EXPECT_TRUE(model->getLink("tool")->collision_array.empty());
    const auto shoulder = model->getJoint("shoulder");
    ASSERT_TRUE(shoulder);
    EXPECT_EQ(shoulder->type, urdf::Joint::REVOLUTE);
    EXPECT_EQ(shoulder->axis.y, 1.0);
    EXPECT_EQ(shoulder->limits->effort, 10.0);
    EXPECT_EQ(shoulder->parent_to_joint_origin_transform.position.z, 1.0);
    EXPECT_NE(text.find("Gazebo/Blue"), std::string::npos);
    EXPECT_NE(text.find("a comment"), std::string::npos);
    EXPECT_NE(text.find("package://x/arm.stl"), std::string::npos);

    EXPECT_THROW(write_urdf_spheres(path, links, "", "<robot><link name=\"base\"/>"), Error);  // not XML
    EXPECT_THROW(write_urdf_spheres(path, links, "", "<model/>"), Error);
    try {
        write_urdf_spheres(path, links, "", "<robot name=\"r\"><link name=\"base\"/></robot>");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'arm' is not in the source URDF"), std::string::npos) << e.what();
    }
    EXPECT_EQ(read_text(path), text);  // the failures left the file alone
}

TEST_F(LinkSphereFiles, MjcfPosesComposeToTheLinkTransforms) {
    const auto links = small_tree();
    const std::string path = file("robot.xml");
    write_mjcf(path, links, "model");
    TiXmlDocument doc;
    ASSERT_TRUE(doc.LoadFile(path)) << doc.ErrorDesc();
    const TiXmlElement* mujoco = doc.RootElement();
    ASSERT_EQ(mujoco->ValueStr(), "mujoco");
    EXPECT_STREQ(mujoco->Attribute("model"), "model");
    EXPECT_STREQ(mujoco->FirstChildElement("compiler")->Attribute("angle"), "radian");

    std::map<std::string, Eigen::Isometry3d> world;
    std::map<std::string, const TiXmlElement*> element;
    std::function<void(const TiXmlElement*, const Eigen::Isometry3d&)> walk = [&](const TiXmlElement* parent,
                                                                                   const Eigen::Isometry3d& at) {
        for (const TiXmlElement* b = parent->FirstChildElement("body"); b; b = b->NextSiblingElement("body")) {
            const auto p = numbers(b->Attribute("pos")), q = numbers(b->Attribute("quat"));
            EXPECT_EQ(p.size(), 3u);
            EXPECT_EQ(q.size(), 4u);
            Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
            local.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
            local.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
            world[b->Attribute("name")] = at * local;
            element[b->Attribute("name")] = b;
            walk(b, at * local);
        }
    };
    walk(mujoco->FirstChildElement("worldbody"), Eigen::Isometry3d::Identity());
    ASSERT_EQ(world.size(), 3u);
    const Eigen::Isometry3d base = links[0].origin, arm = base * links[1].origin, tool = arm * links[2].origin;
    expect_same_pose(world["base"], base);
    expect_same_pose(world["arm"], arm);
    expect_same_pose(world["tool"], tool);
    EXPECT_EQ(element["tool"]->Parent(), element["arm"]);

    const TiXmlElement* hinge = element["arm"]->FirstChildElement("joint");
    ASSERT_TRUE(hinge);
    EXPECT_STREQ(hinge->Attribute("name"), "shoulder");
    EXPECT_STREQ(hinge->Attribute("type"), "hinge");
    EXPECT_STREQ(hinge->Attribute("limited"), "true");
    EXPECT_EQ(numbers(hinge->Attribute("range")), (std::vector<double>{-1.5, 2.0}));
    EXPECT_EQ(numbers(hinge->Attribute("axis")), (std::vector<double>{0, 0, 1}));
    EXPECT_FALSE(element["tool"]->FirstChildElement("joint"));
    EXPECT_FALSE(element["base"]->FirstChildElement("joint"));

    for (const auto& l : links) {
        std::size_t k = 0;
        for (const TiXmlElement* g = element[l.name]->FirstChildElement("geom"); g; g = g->NextSiblingElement("geom"), ++k) {
            ASSERT_LT(k, l.spheres.size());
            EXPECT_STREQ(g->Attribute("type"), "sphere");
            const auto c = numbers(g->Attribute("pos"));
            for (int d = 0; d < 3; ++d) EXPECT_EQ(c[std::size_t(d)], l.spheres.centers(Eigen::Index(k), d));
            EXPECT_EQ(numbers(g->Attribute("size")), std::vector<double>{l.spheres.radii[Eigen::Index(k)]});
        }
        EXPECT_EQ(k, l.spheres.size()) << l.name;
    }
}

TEST_F(LinkSphereFiles, ExtensionPicksTheWriter) {
    const auto links = small_tree();
    write_link_spheres(file("a.URDF"), links, "r");
    EXPECT_TRUE(urdf::parseURDF(read_text(file("a.URDF"))));
    write_link_spheres(file("a.yaml"), links, "r");
    EXPECT_TRUE(YAML::LoadFile(file("a.yaml"))["collision_spheres"]["arm"]);
    write_link_spheres(file("a.mjcf"), links, "r");
    EXPECT_NE(read_text(file("a.mjcf")).find("<mujoco model=\"r\">"), std::string::npos);
    write_link_spheres(file("a.json"), links, "r");
    EXPECT_EQ(nlohmann::json::parse(read_text(file("a.json")))["links"].size(), 3u);
    EXPECT_NO_THROW(check_link_spheres_path(file("b.yml")));
    EXPECT_FALSE(fs::exists(file("b.yml")));
}

TEST_F(LinkSphereFiles, ErrorsNameTheFileAndLeaveItAlone) {
    const std::string path = file("keep.json");
    write_bytes(path, "old contents\n");
    const auto expect_error = [&](const std::string& where, const std::vector<LinkSpheres>& links,
                                  const std::string& says) {
        try {
            write_link_spheres(where, links, "r");
            ADD_FAILURE() << "no error for " << says;
        } catch (const Error& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find(where), std::string::npos) << what;
            EXPECT_NE(what.find(says), std::string::npos) << what;
        }
    };
    const auto good = small_tree();
    expect_error(file("x.txt"), good, "unknown extension");
    expect_error(file("missing/x.json"), good, "does not exist");
    auto bad = good;
    bad[1].spheres.centers(1, 2) = std::nan("");
    expect_error(path, bad, "link 'arm'");
    bad = good;
    bad[1].spheres.radii[0] = -1;
    expect_error(path, bad, "link 'arm'");
    bad = good;
    bad[2].name = "arm";
    expect_error(path, bad, "two links are named 'arm'");
    bad = good;
    bad[2].parent = "elbow";
    expect_error(path, bad, "parent 'elbow' is not one of the links");
    bad = good;
    bad[0].parent = "tool";  // base <- tool <- arm <- base
    expect_error(path, bad, "cycle");
    bad = good;
    bad[1].origin.linear() *= 2.0;
    expect_error(path, bad, "not a rotation");
    bad = good;
    bad[1].lower = 3.0;
    expect_error(path, bad, "lower limit");
    expect_error(path, {}, "no links");
    EXPECT_EQ(read_text(path), "old contents\n");
    for (const auto& entry : fs::directory_iterator(dir_))  // no temporary file left behind
        EXPECT_EQ(entry.path().filename().string().find(".uos-"), std::string::npos) << entry.path();

    for (const std::string format : {"urdf", "yaml", "xml"}) {  // every writer checks the links
        const std::string other = file("keep." + format);
        write_bytes(other, "old\n");
        bad = good;
        bad[0].parent = "tool";
        expect_error(other, bad, "cycle");
        EXPECT_EQ(read_text(other), "old\n");
    }
}

TEST_F(LinkSphereFiles, EveryJointKind) {
    const JointKind kinds[] = {JointKind::Fixed,    JointKind::Revolute, JointKind::Continuous,
                               JointKind::Prismatic, JointKind::Floating, JointKind::Planar};
    const int types[] = {urdf::Joint::FIXED,     urdf::Joint::REVOLUTE, urdf::Joint::CONTINUOUS,
                         urdf::Joint::PRISMATIC, urdf::Joint::FLOATING, urdf::Joint::PLANAR};
    std::vector<LinkSpheres> links(7);
    links[0].name = "root";
    for (int k = 0; k < 6; ++k) {
        auto& l = links[std::size_t(k + 1)];
        l.name = "l" + std::to_string(k);
        l.parent = links[std::size_t(k)].name;  // a chain
        l.joint_kind = kinds[k];
        l.axis = {0, 2, 0};  // written normalised
        l.lower = -0.25;
        l.upper = 0.5;
    }
    write_urdf_spheres(file("kinds.urdf"), links, "kinds");
    const auto model = urdf::parseURDF(read_text(file("kinds.urdf")));
    ASSERT_TRUE(model);
    for (int k = 0; k < 6; ++k) {
        const auto joint = model->getJoint("l" + std::to_string(k) + "_joint");
        ASSERT_TRUE(joint);
        EXPECT_EQ(int(joint->type), types[k]) << k;
        if (kinds[k] != JointKind::Fixed && kinds[k] != JointKind::Floating) EXPECT_EQ(joint->axis.y, 1.0) << k;
        if (kinds[k] == JointKind::Revolute || kinds[k] == JointKind::Prismatic) {
            EXPECT_EQ(joint->limits->lower, -0.25);
            EXPECT_EQ(joint->limits->upper, 0.5);
        }
    }
    write_mjcf(file("kinds.xml"), links, "kinds");
    const std::string mjcf = read_text(file("kinds.xml"));
    EXPECT_NE(mjcf.find("type=\"slide\" axis=\"0 1 0\" limited=\"true\" range=\"-0.25 0.5\""), std::string::npos);
    EXPECT_NE(mjcf.find("type=\"ball\""), std::string::npos);
    EXPECT_NE(mjcf.find("name=\"l5_joint_rot\" type=\"hinge\" axis=\"0 1 0\""), std::string::npos) << mjcf;
}
