// Robot sphere sets: the budget split, per-link frames checked by forward kinematics,
// per-link containment, and the written URDF / YAML / JSON read back by planners' parsers.
#include <gtest/gtest.h>
#include <unistd.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>

#include "test_sampling.h"
#include "test_support.h"
#include "uos/core/error.h"
#include "uos/convert/internal/fast_winding_number.h"
#include "uos/io/link_sphere_files.h"
#include "uos/convert/robot_spheres.h"

namespace fs = std::filesystem;

namespace uos {
namespace {

std::size_t total(const std::vector<std::size_t>& v) { return std::accumulate(v.begin(), v.end(), std::size_t(0)); }

TEST(RobotBudget, ProportionalToAreaAndExact) {
    const std::vector<std::string> names{"a", "b", "c"};
    const auto c = split_budget(names, {1.0, 2.0, 7.0}, 20, {});
    EXPECT_EQ(c, (std::vector<std::size_t>{2, 4, 14}));
    for (std::size_t b : {3u, 4u, 7u, 11u, 97u}) {
        const auto d = split_budget(names, {1.0, 2.0, 7.0}, b, {});
        EXPECT_EQ(total(d), b);
        for (auto n : d) EXPECT_GE(n, 1u);
    }
    // Largest remainder: 10 * (1/3 each) = 3.33 -> 4, 3, 3 (ties to the earlier link).
    EXPECT_EQ(split_budget(names, {1.0, 1.0, 1.0}, 10, {}), (std::vector<std::size_t>{4, 3, 3}));
}

TEST(RobotBudget, SmallLinksGetOne) {
    // A tiny link's share (10 * 0.001) is below one: it gets one, the others share the 9 left.
    const auto c = split_budget({"big", "tiny", "mid"}, {2.0, 0.003, 1.0}, 10, {});
    EXPECT_EQ(c, (std::vector<std::size_t>{6, 1, 3}));
}

TEST(RobotBudget, OverridesFirst) {
    const std::vector<std::string> names{"a", "b", "c"};
    const auto c = split_budget(names, {1.0, 1.0, 2.0}, 20, {{"c", 4}});
    EXPECT_EQ(c[2], 4u);
    EXPECT_EQ(c[0] + c[1], 16u);
    EXPECT_EQ(c[0], 8u);
    EXPECT_EQ(split_budget(names, {1.0, 1.0, 1.0}, 6, {{"a", 1}, {"b", 2}, {"c", 3}}),
              (std::vector<std::size_t>{1, 2, 3}));
}

TEST(RobotBudget, Errors) {
    const std::vector<std::string> names{"a", "b", "c"};
    const std::vector<double> areas{1.0, 1.0, 1.0};
    EXPECT_THROW(split_budget(names, areas, 2, {}), Error);               // fewer than the links
    EXPECT_THROW(split_budget(names, areas, 10, {{"zz", 2}}), Error);     // unknown link
    EXPECT_THROW(split_budget(names, areas, 10, {{"a", 0}}), Error);      // zero
    EXPECT_THROW(split_budget(names, areas, 10, {{"a", 11}}), Error);     // over the budget
    EXPECT_THROW(split_budget(names, areas, 10, {{"a", 9}}), Error);      // nothing left for b and c
    EXPECT_THROW(split_budget(names, areas, 10, {{"a", 2}, {"b", 2}, {"c", 2}}), Error);  // all named, sum != B
    try {
        split_budget(names, areas, 10, {{"zz", 2}});
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'zz'"), std::string::npos) << e.what();
    }
}

/// The acceptance robot: CGAL meshes on three links (one with an anisotropic scale, one
/// visual-only), a box link, a capsule plus box link (two parts: the solid's surface), a
/// root without geometry; every joint offset and rotated.
struct TestRobot {
    fs::path dir, urdf;
    RobotModel model;
    std::vector<LinkSpheres> links;
    std::set<std::string> stages;
    static constexpr std::size_t budget = 30;

    TestRobot() {
        dir = fs::temp_directory_path() / ("uos-robot-spheres-" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir / "meshes");
        for (const char* m : {"hand.off", "knot1.off", "elephant.off"})
            fs::copy_file(test::cgal_mesh(m), dir / "meshes" / m);
        urdf = dir / "robot.urdf";
        std::ofstream(urdf) << R"(<?xml version="1.0"?>
<robot name="testbot">
  <link name="world"/>
  <link name="base">
    <visual><geometry><box size="0.3 0.2 0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.05" rpy="0 0 0.2"/><geometry><box size="0.3 0.2 0.1"/></geometry></collision>
  </link>
  <link name="upper">
    <visual><geometry><mesh filename="meshes/hand.off" scale="0.3 0.3 0.3"/></geometry></visual>
    <collision><origin xyz="0 0 0.15" rpy="0.2 0 0"/>
      <geometry><mesh filename="meshes/hand.off" scale="0.3 0.3 0.3"/></geometry></collision>
  </link>
  <link name="fore">
    <collision><origin xyz="0.02 0 0" rpy="0 0.3 0"/>
      <geometry><mesh filename="meshes/knot1.off" scale="0.25 0.35 0.25"/></geometry></collision>
  </link>
  <link name="tool">
    <visual><geometry><mesh filename="meshes/elephant.off" scale="0.2 0.2 0.2"/></geometry></visual>
  </link>
  <link name="tip">
    <collision><origin xyz="0 0 0.05" rpy="1.2 0 0"/><geometry><capsule radius="0.03" length="0.1"/></geometry></collision>
    <collision><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></collision>
  </link>
  <joint name="world_base" type="fixed"><parent link="world"/><child link="base"/>
    <origin xyz="0.1 0 0" rpy="0 0 0.3"/></joint>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0.5 -0.3 0.8"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="2" effort="10" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0.05 0.3" rpy="-0.4 0.6 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="fore"/><child link="tool"/>
    <origin xyz="0.2 0 0.05" rpy="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>
  <joint name="tip_mount" type="fixed"><parent link="tool"/><child link="tip"/>
    <origin xyz="0 0 0.1" rpy="0 0.7 0.4"/></joint>
</robot>
)";
        model = read_robot(urdf.string());
        RobotSphereOptions o;
        o.budget = budget;
        o.overrides = {{"tip", 3}};
        o.resolution = 32;
        links = robot_spheres(model, o, Progress([this](const std::string& s, double) {
                                  stages.insert(s);
                                  return true;
                              }));
    }
    ~TestRobot() { fs::remove_all(dir); }

    const RobotLink& link(const std::string& name) const {
        for (const auto& l : model.links)
            if (l.name == name) return l;
        throw Error("no link " + name);
    }
    /// World poses at q = 0 by forward kinematics over the LinkSpheres tree.
    std::map<std::string, Eigen::Isometry3d> world_poses() const {
        std::map<std::string, Eigen::Isometry3d> w;
        for (const auto& l : links)  // parents come first
            w[l.name] = (l.parent.empty() ? Eigen::Isometry3d::Identity() : w.at(l.parent)) * l.origin;
        return w;
    }
};

const TestRobot& robot() {
    static const TestRobot r;
    return r;
}

TriangleMesh placed(TriangleMesh m, const Eigen::Isometry3d& x) {
    for (auto& v : m.vertices) v = x * v;
    return m;
}

SphereSet placed(const SphereSet& s, const Eigen::Isometry3d& x) {
    SphereSet out = s;
    for (Eigen::Index i = 0; i < s.centers.rows(); ++i)
        out.centers.row(i) = (x * Vec3(s.centers.row(i).transpose())).transpose();
    return out;
}

/// The largest distance by which a sample lies outside the union.
double worst_outside(const std::vector<Vec3>& samples, const SphereSet& s) {
    double worst = 0;
    for (const Vec3& p : samples) {
        double best = 1e300;
        for (Eigen::Index i = 0; i < s.centers.rows(); ++i)
            best = std::min(best, (p - Vec3(s.centers.row(i).transpose())).norm() - s.radii[i]);
        worst = std::max(worst, best);
    }
    return worst;
}

TEST(RobotSpheres, BudgetMetExactly) {
    const auto& r = robot();
    ASSERT_EQ(r.links.size(), 6u);
    std::size_t sum = 0;
    for (const auto& l : r.links) {
        if (l.name == "world") {
            EXPECT_TRUE(l.spheres.empty());
            continue;
        }
        EXPECT_GE(l.spheres.size(), 1u) << l.name;
        sum += l.spheres.size();
        validate_spheres(l.spheres, l.name);
        EXPECT_GT(l.diagonal, 0) << l.name;
        EXPECT_GT(l.seconds, 0) << l.name;
        EXPECT_TRUE(r.stages.count("link " + l.name)) << l.name;
    }
    EXPECT_EQ(sum, TestRobot::budget);
    EXPECT_EQ(r.links.back().name, "tip");
    EXPECT_EQ(r.links.back().spheres.size(), 3u);  // the override
}

TEST(RobotSpheres, TreeFromJoints) {
    const auto& r = robot();
    EXPECT_EQ(r.links[0].name, "world");
    EXPECT_TRUE(r.links[0].parent.empty());
    const LinkSpheres& upper = r.links[2];
    EXPECT_EQ(upper.name, "upper");
    EXPECT_EQ(upper.parent, "base");
    EXPECT_EQ(upper.joint, "shoulder");
    EXPECT_EQ(upper.joint_kind, JointKind::Revolute);
    EXPECT_TRUE(upper.axis.isApprox(Vec3::UnitZ()));
    EXPECT_DOUBLE_EQ(upper.lower, -1.5);
    EXPECT_TRUE(upper.origin.isApprox(r.model.parent_joint("upper")->origin));
    EXPECT_EQ(r.links[4].joint_kind, JointKind::Prismatic);
    EXPECT_EQ(r.links[5].joint_kind, JointKind::Fixed);
}

// Each link's spheres are in its own frame: placed in the world by forward kinematics at
// q = 0 they contain dense samples of the link's world-placed geometry up to the link's
// reported worst gap plus 0.5% of its diagonal (independent samples, another seed than the
// fit's), their centres lie in or at that geometry, and the parent's frame instead fails.
TEST(RobotSpheres, LinkFramesAndContainment) {
    const auto& r = robot();
    const auto world = r.world_poses();
    for (const auto& l : r.links) {
        if (l.spheres.empty()) continue;
        SCOPED_TRACE(l.name);
        const TriangleMesh mesh = placed(link_mesh(r.link(l.name)), world.at(l.name));
        const auto samples = test::surface_samples(mesh, 20000, 1234);
        const SphereSet spheres = placed(l.spheres, world.at(l.name));
        const double tol = 0.005 * l.diagonal;
        EXPECT_LE(worst_outside(samples, spheres), l.worst_gap + tol);
        for (Eigen::Index i = 0; i < spheres.centers.rows(); ++i) {
            const Vec3 c = spheres.centers.row(i).transpose();
            double nearest = 1e300;
            for (const Vec3& p : samples) nearest = std::min(nearest, (p - c).norm());
            EXPECT_TRUE(winding_number_exact(mesh, c) > 0.5 || nearest < 0.05 * l.diagonal)
                << "centre " << c.transpose() << " is " << nearest << " outside";
        }
        const SphereSet wrong = placed(l.spheres, world.at(l.parent));
        EXPECT_GT(worst_outside(samples, wrong), l.worst_gap + 10 * tol) << "the parent's frame passes too";
    }
}

TEST(RobotSpheres, WrittenFilesReadBack) {
    const auto& r = robot();
    const fs::path out = r.dir / "out";
    fs::create_directories(out);
    write_link_spheres((out / "s.urdf").string(), r.links, r.model.name, r.model.source);
    write_link_spheres((out / "s.yaml").string(), r.links, r.model.name);
    write_link_spheres((out / "s.json").string(), r.links, r.model.name);

    const auto u = urdf::parseURDFFile((out / "s.urdf").string());
    ASSERT_TRUE(u);
    EXPECT_EQ(u->getName(), "testbot");
    for (const auto& l : r.links) {
        SCOPED_TRACE(l.name);
        const auto ul = u->getLink(l.name);
        ASSERT_TRUE(ul);
        ASSERT_EQ(ul->collision_array.size(), l.spheres.size());
        for (std::size_t i = 0; i < l.spheres.size(); ++i) {
            const auto& g = ul->collision_array[i]->geometry;
            ASSERT_EQ(g->type, urdf::Geometry::SPHERE);
            EXPECT_NEAR(static_cast<const urdf::Sphere&>(*g).radius, l.spheres.radii[Eigen::Index(i)], 1e-9);
            const auto& p = ul->collision_array[i]->origin.position;
            EXPECT_NEAR((Vec3(p.x, p.y, p.z) - Vec3(l.spheres.centers.row(Eigen::Index(i)).transpose())).norm(), 0,
                        1e-9);
        }
    }
    // Visuals kept: base's box, upper's and tool's meshes.
    EXPECT_EQ(u->getLink("base")->visual_array.size(), 1u);
    ASSERT_TRUE(u->getLink("tool")->visual);
    EXPECT_EQ(u->getLink("tool")->visual->geometry->type, urdf::Geometry::MESH);
    EXPECT_EQ(u->getJoint("shoulder")->type, urdf::Joint::REVOLUTE);

    const YAML::Node y = YAML::LoadFile((out / "s.yaml").string());
    const YAML::Node cs = y["collision_spheres"];
    ASSERT_TRUE(cs.IsMap());
    std::size_t keys = 0;
    for (const auto& l : r.links) {
        if (l.spheres.empty()) continue;
        ++keys;
        ASSERT_TRUE(cs[l.name]) << l.name;
        ASSERT_EQ(cs[l.name].size(), l.spheres.size()) << l.name;
        EXPECT_EQ(cs[l.name][0]["center"].size(), 3u);
        EXPECT_NEAR(cs[l.name][0]["radius"].as<double>(), l.spheres.radii[0], 1e-9);
    }
    EXPECT_LE(cs.size(), r.links.size());
    EXPECT_GE(cs.size(), keys);

    std::ifstream jf(out / "s.json");
    const auto j = nlohmann::json::parse(jf);
    ASSERT_EQ(j["links"].size(), r.links.size());
    for (std::size_t i = 0; i < r.links.size(); ++i) {
        EXPECT_EQ(j["links"][i]["name"], r.links[i].name);
        EXPECT_EQ(j["links"][i]["spheres"].size(), r.links[i].spheres.size());
    }
}

TEST(RobotSpheres, BadBudgetsNameTheLink) {
    const RobotModel& m = robot().model;
    RobotSphereOptions o;
    o.budget = 30;
    auto message = [&](const RobotSphereOptions& opt) -> std::string {
        try {
            robot_spheres(m, opt);
        } catch (const Error& e) {
            return e.what();
        }
        return "";
    };
    o.overrides = {{"ghost", 2}};
    EXPECT_NE(message(o).find("'ghost'"), std::string::npos) << message(o);
    o.overrides = {{"world", 2}};  // exists, but has no geometry
    EXPECT_NE(message(o).find("no geometry"), std::string::npos) << message(o);
    o.overrides = {{"tip", 40}};
    EXPECT_NE(message(o).find("more than the budget"), std::string::npos) << message(o);
    o.overrides.clear();
    o.budget = 4;  // 5 links with geometry
    EXPECT_NE(message(o).find("too small"), std::string::npos) << message(o);
}

TEST(RobotSpheres, BadPrimitiveNamesTheLink) {
    RobotModel m;
    m.name = "flat";
    RobotLink l;
    l.name = "plate";
    LinkGeometry g;
    g.kind = GeometryKind::Box;
    g.size = Vec3(0.1, 0.1, 0.0);
    l.geometries = {g};
    m.links = {l};
    RobotSphereOptions o;
    o.budget = 3;
    try {
        robot_spheres(m, o);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("link 'plate'"), std::string::npos) << "message: " << e.what();
    }
}

// An open mesh (a box without its top, scaled) takes the closed surface of its winding-number
// solid; the spheres still hold the open mesh's own faces.
TEST(RobotSpheres, OpenMeshTakesItsSolid) {
    const fs::path dir = fs::temp_directory_path() / ("uos-robot-open-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    {
        std::ofstream off(dir / "cup.off");
        off << "OFF\n8 10 0\n";
        for (int i = 0; i < 8; ++i) off << (i & 1 ? 0.5 : -0.5) << ' ' << (i & 2 ? 0.5 : -0.5) << ' ' << (i & 4 ? 0.5 : -0.5) << '\n';
        // box_mesh's faces but the two of +z.
        off << "3 0 2 3\n3 0 3 1\n3 0 1 5\n3 0 5 4\n3 2 6 7\n3 2 7 3\n3 0 4 6\n3 0 6 2\n3 1 3 7\n3 1 7 5\n";
    }
    RobotModel m;
    m.name = "cup";
    RobotLink l;
    l.name = "cup";
    LinkGeometry g;
    g.kind = GeometryKind::Mesh;
    g.mesh_path = (dir / "cup.off").string();
    g.scale = Vec3(0.1, 0.2, 0.1);
    l.geometries = {g};
    m.links = {l};
    RobotSphereOptions o;
    o.budget = 6;
    o.resolution = 24;
    const auto out = robot_spheres(m, o);
    const auto samples = test::surface_samples(link_mesh(l), 20000, 99);
    fs::remove_all(dir);
    ASSERT_EQ(out[0].spheres.size(), 6u);
    EXPECT_LE(worst_outside(samples, out[0].spheres), out[0].worst_gap + 0.005 * out[0].diagonal);
}

TEST(RobotSpheres, CountAboveCandidatesConvertsFiner) {
    RobotModel m;
    m.name = "one";
    RobotLink l;
    l.name = "ball";
    LinkGeometry g;
    g.kind = GeometryKind::Sphere;
    g.radius = 0.05;
    l.geometries = {g};
    m.links = {l};
    RobotSphereOptions o;
    o.budget = 60;
    o.resolution = 4;  // a handful of candidates; the retries at 8 and 16 give enough
    const auto out = robot_spheres(m, o);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].spheres.size(), 60u);
}

}  // namespace
}  // namespace uos
