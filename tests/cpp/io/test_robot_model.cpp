// Reading URDFs: links, geometry, mesh file resolution, capsules, joints and errors.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_support.h"
#include "uos/core/error.h"
#include "uos/io/robot_model.h"

namespace fs = std::filesystem;

namespace uos {
namespace {

/// URDF rpy: roll about x, then pitch about y, then yaw about z (fixed axes).
Eigen::Matrix3d rpy(double r, double p, double y) {
    return (Eigen::AngleAxisd(y, Vec3::UnitZ()) * Eigen::AngleAxisd(p, Vec3::UnitY()) *
            Eigen::AngleAxisd(r, Vec3::UnitX()))
        .toRotationMatrix();
}

void write_file(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
}

/// A workspace: src/arm_description/{urdf/arm.urdf, meshes/hand.off, meshes/elephant.off};
/// elsewhere/knot_pkg/meshes/knot1.off (found through $ROS_PACKAGE_PATH only).
class RobotModelTest : public ::testing::Test {
protected:
    void SetUp() override {
        root = fs::temp_directory_path() / ("uos-robot-model-" + std::to_string(::getpid()));
        fs::remove_all(root);
        pkg = root / "ws" / "src" / "arm_description";
        fs::create_directories(pkg / "meshes");
        fs::create_directories(root / "elsewhere" / "knot_pkg" / "meshes");
        fs::copy_file(test::cgal_mesh("hand.off"), pkg / "meshes" / "hand.off");
        fs::copy_file(test::cgal_mesh("elephant.off"), pkg / "meshes" / "elephant.off");
        fs::copy_file(test::cgal_mesh("knot1.off"), root / "elsewhere" / "knot_pkg" / "meshes" / "knot1.off");
        if (const char* old = std::getenv("ROS_PACKAGE_PATH")) saved = old, had = true;
        ::setenv("ROS_PACKAGE_PATH", ("/nonexistent:" + (root / "elsewhere").string()).c_str(), 1);
        urdf = pkg / "urdf" / "arm.urdf";
    }
    void TearDown() override {
        if (had)
            ::setenv("ROS_PACKAGE_PATH", saved.c_str(), 1);
        else
            ::unsetenv("ROS_PACKAGE_PATH");
        fs::remove_all(root);
    }
    std::string arm_urdf() const {
        return R"(<?xml version="1.0"?>
<robot name="arm">
  <link name="world"/>
  <link name="base">
    <visual><geometry><box size="0.3 0.2 0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><box size="0.3 0.2 0.1"/></geometry></collision>
  </link>
  <link name="upper">
    <collision>
      <origin xyz="0 0 0.15" rpy="0.2 0 0"/>
      <geometry><mesh filename="package://arm_description/meshes/hand.off" scale="0.3 0.3 0.3"/></geometry>
    </collision>
  </link>
  <link name="fore">
    <collision><geometry><mesh filename="package://knot_pkg/meshes/knot1.off" scale="0.25 0.35 0.25"/></geometry></collision>
  </link>
  <link name="tool">
    <visual><geometry><mesh filename="../meshes/elephant.off"/></geometry></visual>
  </link>
  <link name="tip">
    <visual><geometry><capsule><radius>0.02</radius><length>0.05</length></capsule></geometry></visual>
    <collision><origin xyz="0 0 0.05" rpy="1.5707963 0 0"/><geometry><capsule radius="0.03" length="0.1"/></geometry></collision>
    <collision><geometry><cylinder radius="0.01" length="0.2"/></geometry></collision>
  </link>
  <link name="cam">
    <collision><geometry><mesh filename="file://)" +
               (pkg / "meshes" / "hand.off").string() + R"("/></geometry></collision>
  </link>
  <joint name="world_base" type="fixed"><parent link="world"/><child link="base"/>
    <origin xyz="0.1 0 0" rpy="0 0 0.3"/></joint>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0.5 -0.3 0.8"/><axis xyz="0 0 2"/>
    <limit lower="-1.5" upper="2" effort="10" velocity="1"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0.05 0.3" rpy="-0.4 0.6 0.1"/><axis xyz="0 1 0"/></joint>
  <joint name="slide" type="prismatic"><parent link="fore"/><child link="tool"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>
  <joint name="tip_mount" type="fixed"><parent link="tool"/><child link="tip"/>
    <origin xyz="0 0 0.1" rpy="0 0.7 0"/></joint>
  <joint name="cam_mount" type="fixed"><parent link="base"/><child link="cam"/>
    <origin xyz="0 0.2 0" rpy="0 0 0"/></joint>
</robot>
)";
    }
    fs::path root, pkg, urdf;
    std::string saved;
    bool had = false;
};

TEST_F(RobotModelTest, LinksInTreeOrderWithGeometry) {
    write_file(urdf, arm_urdf());
    const RobotModel m = read_robot(urdf.string());
    EXPECT_EQ(m.name, "arm");
    EXPECT_EQ(m.path, urdf.string());
    EXPECT_NE(m.source.find("<capsule radius=\"0.03\""), std::string::npos);  // the text as read
    std::vector<std::string> names;
    for (const auto& l : m.links) names.push_back(l.name);
    // Depth first; base's children in file order (upper before cam, not alphabetical).
    EXPECT_EQ(names, (std::vector<std::string>{"world", "base", "upper", "fore", "tool", "tip", "cam"}));
    EXPECT_TRUE(m.links[0].geometries.empty());

    const RobotLink& base = m.links[1];
    ASSERT_EQ(base.geometries.size(), 1u);
    EXPECT_FALSE(base.from_visual);
    EXPECT_EQ(base.geometries[0].kind, GeometryKind::Box);
    EXPECT_TRUE(base.geometries[0].size.isApprox(Vec3(0.3, 0.2, 0.1)));
    EXPECT_TRUE(base.geometries[0].origin.translation().isApprox(Vec3(0, 0, 0.05)));

    const LinkGeometry& hand = m.links[2].geometries.at(0);
    EXPECT_EQ(hand.kind, GeometryKind::Mesh);
    EXPECT_EQ(hand.filename, "package://arm_description/meshes/hand.off");
    EXPECT_TRUE(fs::equivalent(hand.mesh_path, pkg / "meshes" / "hand.off"));
    EXPECT_TRUE(hand.scale.isApprox(Vec3::Constant(0.3)));
    EXPECT_TRUE(hand.origin.linear().isApprox(rpy(0.2, 0, 0), 1e-9));
    EXPECT_TRUE(hand.origin.translation().isApprox(Vec3(0, 0, 0.15)));

    const LinkGeometry& knot = m.links[3].geometries.at(0);  // through $ROS_PACKAGE_PATH
    EXPECT_TRUE(fs::equivalent(knot.mesh_path, root / "elsewhere" / "knot_pkg" / "meshes" / "knot1.off"));
    EXPECT_TRUE(knot.scale.isApprox(Vec3(0.25, 0.35, 0.25)));

    const RobotLink& tool = m.links[4];  // visual only, relative path
    EXPECT_TRUE(tool.from_visual);
    ASSERT_EQ(tool.geometries.size(), 1u);
    EXPECT_TRUE(fs::equivalent(tool.geometries[0].mesh_path, pkg / "meshes" / "elephant.off"));

    const RobotLink& tip = m.links[5];  // its collisions, not its (Gazebo-form capsule) visual
    EXPECT_FALSE(tip.from_visual);
    ASSERT_EQ(tip.geometries.size(), 2u);
    EXPECT_EQ(tip.geometries[0].kind, GeometryKind::Capsule);
    EXPECT_DOUBLE_EQ(tip.geometries[0].radius, 0.03);
    EXPECT_DOUBLE_EQ(tip.geometries[0].length, 0.1);
    EXPECT_TRUE(tip.geometries[0].origin.linear().isApprox(rpy(1.5707963, 0, 0), 1e-9));
    EXPECT_EQ(tip.geometries[1].kind, GeometryKind::Cylinder);  // a real cylinder stays one
    EXPECT_DOUBLE_EQ(tip.geometries[1].length, 0.2);

    EXPECT_TRUE(fs::equivalent(m.links[6].geometries.at(0).mesh_path, pkg / "meshes" / "hand.off"));  // file://
}

TEST_F(RobotModelTest, Joints) {
    write_file(urdf, arm_urdf());
    const RobotModel m = read_robot(urdf.string());
    ASSERT_EQ(m.joints.size(), 6u);
    EXPECT_EQ(m.parent_joint("world"), nullptr);
    const RobotJoint* s = m.parent_joint("upper");
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->name, "shoulder");
    EXPECT_EQ(s->parent, "base");
    EXPECT_EQ(s->kind, JointKind::Revolute);
    EXPECT_TRUE(s->origin.translation().isApprox(Vec3(0, 0, 0.1)));
    EXPECT_TRUE(s->origin.linear().isApprox(rpy(0.5, -0.3, 0.8), 1e-9));
    EXPECT_TRUE(s->axis.isApprox(Vec3::UnitZ()));  // normalised
    EXPECT_DOUBLE_EQ(s->lower, -1.5);
    EXPECT_DOUBLE_EQ(s->upper, 2.0);
    EXPECT_EQ(m.parent_joint("fore")->kind, JointKind::Continuous);
    EXPECT_EQ(m.parent_joint("tool")->kind, JointKind::Prismatic);
    EXPECT_DOUBLE_EQ(m.parent_joint("tool")->upper, 0.1);
    EXPECT_EQ(m.parent_joint("base")->kind, JointKind::Fixed);
    EXPECT_TRUE(m.parent_joint("base")->origin.linear().isApprox(rpy(0, 0, 0.3), 1e-9));
}

/// The error's message, or "" when @p f does not throw uos::Error.
template <class F>
std::string error_of(F f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST_F(RobotModelTest, MissingFile) {
    const std::string path = (root / "nope.urdf").string();
    const std::string e = error_of([&] { read_robot(path); });
    EXPECT_NE(e.find(path), std::string::npos) << e;
}

TEST_F(RobotModelTest, MalformedXml) {
    write_file(urdf, "<robot name=\"x\"><link name=\"a\">");
    const std::string e = error_of([&] { read_robot(urdf.string()); });
    EXPECT_NE(e.find(urdf.string()), std::string::npos) << e;
    EXPECT_NE(e.find("not a valid URDF"), std::string::npos) << e;
}

TEST_F(RobotModelTest, NotAUrdfGivesUrdfdomsReason) {
    write_file(urdf, R"(<robot name="x"><link name="a"/>
      <joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint></robot>)");
    const std::string e = error_of([&] { read_robot(urdf.string()); });
    EXPECT_NE(e.find(urdf.string()), std::string::npos) << e;
    EXPECT_NE(e.find("ghost"), std::string::npos) << e;  // urdfdom's own message
}

TEST_F(RobotModelTest, GeometryUrdfdomCannotReadIsAnErrorNotADroppedLink) {
    // urdfdom 3 logs these and returns the model without the element: the link "bad" would
    // have had no geometry, and the robot's spheres none for it, without a word.
    int k = 0;
    for (const char* geometry : {R"(<box size="abc"/>)", R"(<box size="nan 1 1"/>)", "<torus/>"}) {
        write_file(urdf, std::string(R"(<robot name="r"><link name="good"><collision><geometry><box size="1 1 1"/>)"
                                     R"(</geometry></collision></link><link name="bad"><collision><geometry>)") +
                             geometry +
                             R"(</geometry></collision></link><joint name="j" type="fixed"><parent link="good"/>)"
                             R"(<child link="bad"/></joint></robot>)");
        const std::string e = error_of([&] { read_robot(urdf.string()); });
        EXPECT_NE(e.find(urdf.string() + ": not a valid URDF"), std::string::npos) << k << ": " << e;
        EXPECT_NE(e.find("Link [bad]"), std::string::npos) << k << ": " << e;  // urdfdom's words
        ++k;
    }
}

TEST_F(RobotModelTest, MissingMeshNamesLinkAndFile) {
    std::string text = arm_urdf();
    const std::string from = "../meshes/elephant.off";
    text.replace(text.find(from), from.size(), "../meshes/gone.off");
    write_file(urdf, text);
    const std::string e = error_of([&] { read_robot(urdf.string()); });
    EXPECT_NE(e.find("'tool'"), std::string::npos) << e;
    EXPECT_NE(e.find("gone.off"), std::string::npos) << e;
    EXPECT_NE(e.find(urdf.string()), std::string::npos) << e;
}

TEST_F(RobotModelTest, UnknownPackage) {
    std::string text = arm_urdf();
    const std::string from = "package://knot_pkg";
    text.replace(text.find(from), from.size(), "package://no_pkg");
    write_file(urdf, text);
    const std::string e = error_of([&] { read_robot(urdf.string()); });
    EXPECT_NE(e.find("'fore'"), std::string::npos) << e;
    EXPECT_NE(e.find("package://no_pkg/meshes/knot1.off"), std::string::npos) << e;
}

TEST_F(RobotModelTest, CapsuleWithoutRadius) {
    std::string text = arm_urdf();
    const std::string from = "radius=\"0.03\"";
    text.replace(text.find(from), from.size(), "");
    write_file(urdf, text);
    const std::string e = error_of([&] { read_robot(urdf.string()); });
    EXPECT_NE(e.find("'tip'"), std::string::npos) << e;
    EXPECT_NE(e.find("radius"), std::string::npos) << e;
}

TEST(RobotModelResolve, Filenames) {
    EXPECT_EQ(resolve_mesh_filename("file:///a/b.stl", "/x"), "/a/b.stl");
    EXPECT_EQ(resolve_mesh_filename("m/b.stl", "/x/urdf"), "/x/urdf/m/b.stl");
    EXPECT_EQ(resolve_mesh_filename("../m/b.stl", "/x/urdf"), "/x/m/b.stl");
    EXPECT_EQ(resolve_mesh_filename("/abs/b.stl", "/x"), "/abs/b.stl");
    EXPECT_EQ(resolve_mesh_filename("package://surely_no_such_package_here/b.stl", "/"), "");
}

}  // namespace
}  // namespace uos
