// The scene formats read through Assimp (assimp_reader.cpp, by uos::read_mesh): glTF/GLB, FBX,
// COLLADA and 3DS from Debian's assimp-testmodels, welded into closed solids, with units and node
// transforms applied and several meshes merged; damaged or unlisted files are one error naming
// the file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include "test_files.h"
#include "uos/core/error.h"
#include "uos/core/mesh_topology.h"
#include "uos/io/mesh_io.h"

namespace uos::test {
namespace {

namespace fs = std::filesystem;

/// Debian's assimp-testmodels; a missing file fails the test that needs it.
fs::path assimp_model(const std::string& relative) {
    const fs::path p = fs::path("/usr/share/assimp/models") / relative;
    EXPECT_TRUE(fs::exists(p)) << p << " is missing: install assimp-testmodels (scripts/install-deps.sh)";
    return p;
}

void expect_bounds(const TriangleMesh& mesh, const Vec3& lo, const Vec3& hi, double tol) {
    Vec3 a, b;
    mesh_bounds(mesh, a, b);
    EXPECT_LT((a - lo).cwiseAbs().maxCoeff(), tol) << "lower corner " << a.transpose();
    EXPECT_LT((b - hi).cwiseAbs().maxCoeff(), tol) << "upper corner " << b.transpose();
}

void write_text(const fs::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

TEST(AssimpReader, SceneFormatsReadAsClosedWeldedSolids) {
    // A textured box: glTF splits each corner by face (24 vertices); welded, it is the
    // closed 8-vertex cube of side 1.
    for (const char* file : {"glTF2/BoxTextured-glTF-Binary/BoxTextured.glb", "glTF2/BoxTextured-glTF/BoxTextured.gltf",
                             "glTF2/BoxTextured-glTF-Embedded/BoxTextured.gltf"}) {
        SCOPED_TRACE(file);
        const auto mesh = read_mesh(assimp_model(file).string());
        EXPECT_EQ(mesh.vertices.size(), 8u);
        EXPECT_EQ(mesh.triangles.size(), 12u);
        EXPECT_TRUE(mesh_topology(mesh).closed);
        expect_bounds(mesh, Vec3::Constant(-0.5), Vec3::Constant(0.5), 1e-6);
        EXPECT_NEAR(mesh_area(mesh), 6.0, 1e-5);
    }
    // FBX is in centimetres (UnitScaleFactor 1): the 1 cm cube comes in metres.
    for (const char* file : {"FBX/phong_cube.fbx", "FBX/boxWithCompressedCTypeArray.FBX"}) {
        SCOPED_TRACE(file);
        const auto mesh = read_mesh(assimp_model(file).string());
        EXPECT_TRUE(mesh_topology(mesh).closed);
        expect_bounds(mesh, Vec3::Constant(-0.005), Vec3::Constant(0.005), 1e-8);
    }
    // 3DS and COLLADA files of several meshes read as one soup.
    EXPECT_GT(read_mesh(assimp_model("3DS/test1.3ds").string()).triangles.size(), 100u);
    EXPECT_GT(read_mesh(assimp_model("Collada/duck.dae").string()).triangles.size(), 4000u);
}

TEST(AssimpReader, SceneNodesAreMergedWithTheirTransforms) {
    // Two boxes, the second a child node moved up by 0.75 (glTF's TwoBoxes sample).
    const auto mesh = read_mesh(assimp_model("glTF/TwoBoxes/TwoBoxes.gltf").string());
    EXPECT_EQ(mesh.triangles.size(), 24u);
    EXPECT_EQ(mesh_topology(mesh).components, 2u);
    expect_bounds(mesh, Vec3(-0.5, -0.5, -0.5), Vec3(0.5, 1.25, 0.5), 1e-6);
}

TEST(AssimpReader, ColladaUnitsAndNodeTransformsApplyButNotItsUpAxis) {
    // A tetrahedron in millimetres, Z up, placed twice: translated, and translated + rotated
    // 90 degrees about z. Read in metres, in the file's own axes (z stays up).
    const TempDir tmp;
    const fs::path dir = tmp.path;
    const fs::path path = dir / "tet.dae";
    write_text(path, R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="millimeter" meter="0.001"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="tet" name="tet"><mesh>
    <source id="p"><float_array id="pa" count="12">0 0 0 10 0 0 0 20 0 0 0 30</float_array>
      <technique_common><accessor source="#pa" count="4" stride="3"><param name="X" type="float"/>
        <param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="4"><input semantic="VERTEX" source="#v" offset="0"/><p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s">
    <node id="a" name="a"><translate>100 0 0</translate><instance_geometry url="#tet"/></node>
    <node id="b" name="b"><translate>0 0 500</translate><rotate>0 0 1 90</rotate><instance_geometry url="#tet"/></node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)");
    const auto mesh = read_mesh(path.string());
    EXPECT_EQ(mesh.vertices.size(), 8u);
    EXPECT_EQ(mesh.triangles.size(), 8u);
    EXPECT_TRUE(mesh_topology(mesh).closed);
    std::set<std::array<long long, 3>> corners;  // in micrometres, rounded
    for (const Vec3& v : mesh.vertices)
        corners.insert({std::llround(v.x() * 1e6), std::llround(v.y() * 1e6), std::llround(v.z() * 1e6)});
    const std::set<std::array<long long, 3>> expected{
        {100000, 0, 0}, {110000, 0, 0}, {100000, 20000, 0}, {100000, 0, 30000},   // a: + (100, 0, 0) mm
        {0, 0, 500000}, {0, 10000, 500000}, {-20000, 0, 500000}, {0, 0, 530000}};  // b: turned, + (0, 0, 500) mm
    EXPECT_EQ(corners, expected);
}

TEST(AssimpReader, BadSceneFilesAreOneErrorNamingTheFile) {
    const TempDir tmp;
    const fs::path dir = tmp.path;
    auto expect_error = [](const std::string& path, const std::string& part) {
        try {
            read_mesh(path);
            ADD_FAILURE() << path << " was read";
        } catch (const Error& e) {
            const std::string what = e.what();
            EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
            EXPECT_NE(what.find(part), std::string::npos) << what;
            EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
        }
    };
    // Truncated binary glTF, garbage FBX, a glTF whose buffer file is missing, infinities.
    const auto glb = assimp_model("glTF2/BoxTextured-glTF-Binary/BoxTextured.glb");
    std::ifstream in(glb, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    write_text(dir / "cut.glb", bytes.substr(0, bytes.size() / 3));
    expect_error((dir / "cut.glb").string(), "not a readable mesh file");
    write_text(dir / "noise.fbx", std::string(4096, '\x17'));
    expect_error((dir / "noise.fbx").string(), "not a readable mesh file");
    expect_error(assimp_model("glTF2/MissingBin/BoxTextured.gltf").string(), "BoxTextured0.bin");
    expect_error(assimp_model("glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb").string(), "finite");
    // A scene of cameras and lights only holds no triangles.
    expect_error(assimp_model("Collada/cameras.dae").string(), "no triangles");
    // Formats Assimp reads but the product does not list stay refused, with the list.
    write_text(dir / "model.blend", "BLENDER");
    expect_error((dir / "model.blend").string(), ".gltf .glb .fbx .dae .3ds");
}

}  // namespace
}  // namespace uos::test
