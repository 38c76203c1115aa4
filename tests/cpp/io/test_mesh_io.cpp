// uos::read_mesh (the library's own OFF, PLY and STL readers) against CGAL's reader as the
// oracle, on every mesh of CGAL's data set: the same vertices, in order, and the same faces.
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "test_support.h"
#include "uos/core/error.h"
#include "uos/io/mesh_io.h"

namespace uos::test {
namespace {

namespace fs = std::filesystem;

/// Every file of CGAL's data/meshes with a mesh extension (extracted once).
std::vector<fs::path> cgal_mesh_files() {
    const fs::path dir = test_data_dir() / "data" / "meshes";
    if (!fs::exists(dir / "bunny00.off")) cgal_mesh("bunny00.off");
    const std::string cmd = "tar -xzf " + std::string(UOS_CGAL_DATA_TARBALL) + " -C " + test_data_dir().string() +
                            " data/meshes";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string ext = e.path().extension().string();
        if (ext == ".off" || ext == ".ply" || ext == ".stl" || ext == ".obj") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

/// The triangles CGAL's soup fans into, as read_mesh fans them; polygons of fewer than three
/// corners counted apart.
struct Oracle {
    bool readable = false;
    std::vector<Vec3> vertices;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::size_t short_faces = 0;
};

Oracle cgal_read(const fs::path& path) {
    using Point = CGAL::Simple_cartesian<double>::Point_3;
    std::vector<Point> points;
    std::vector<std::vector<std::size_t>> polygons;
    Oracle o;
    try {
        o.readable = CGAL::IO::read_polygon_soup(path.string(), points, polygons);
    } catch (const std::exception&) {
        o.readable = false;
    }
    for (const auto& p : points) o.vertices.emplace_back(p.x(), p.y(), p.z());
    for (const auto& poly : polygons) {
        if (poly.size() < 3) ++o.short_faces;
        for (std::size_t k = 1; k + 1 < poly.size(); ++k)
            o.triangles.push_back({std::uint32_t(poly[0]), std::uint32_t(poly[k]), std::uint32_t(poly[k + 1])});
    }
    return o;
}

TEST(MeshIo, EveryCgalMeshReadsAsCgalReadsIt) {
    const auto files = cgal_mesh_files();
    ASSERT_GT(files.size(), 100u);
    std::size_t compared = 0;
    std::map<std::string, std::string> refused;
    for (const auto& f : files) {
        SCOPED_TRACE(f.filename().string());
        const Oracle o = cgal_read(f);
        TriangleMesh mesh;
        try {
            mesh = read_mesh(f.string());
        } catch (const Error& e) {
            refused[f.filename().string()] = e.what();
            // A refusal names the file and is for a reason CGAL's soup shows too.
            EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
            // CGAL reads prim.off's seven declared faces and drops the eighth without a word.
            const bool said_why = std::string(e.what()).find("data after the") != std::string::npos;
            EXPECT_TRUE(!o.readable || o.triangles.empty() || o.short_faces > 0 || said_why) << e.what();
            continue;
        }
        ASSERT_TRUE(o.readable);
        if (f.extension() == ".stl") {
            // STL repeats corners; both readers merge equal ones: compare the triangles' corners.
            std::multiset<std::array<double, 9>> a, b;
            for (const auto& t : mesh.triangles)
                a.insert({mesh.vertices[t[0]].x(), mesh.vertices[t[0]].y(), mesh.vertices[t[0]].z(),
                          mesh.vertices[t[1]].x(), mesh.vertices[t[1]].y(), mesh.vertices[t[1]].z(),
                          mesh.vertices[t[2]].x(), mesh.vertices[t[2]].y(), mesh.vertices[t[2]].z()});
            for (const auto& t : o.triangles)
                b.insert({o.vertices[t[0]].x(), o.vertices[t[0]].y(), o.vertices[t[0]].z(), o.vertices[t[1]].x(),
                          o.vertices[t[1]].y(), o.vertices[t[1]].z(), o.vertices[t[2]].x(), o.vertices[t[2]].y(),
                          o.vertices[t[2]].z()});
            EXPECT_TRUE(a == b);
            EXPECT_EQ(mesh.vertices.size(), o.vertices.size());
        } else {
            ASSERT_EQ(mesh.vertices.size(), o.vertices.size());
            for (std::size_t i = 0; i < o.vertices.size(); ++i)
                ASSERT_EQ(mesh.vertices[i], o.vertices[i]) << "vertex " << i;
            EXPECT_EQ(o.short_faces, 0u);
            EXPECT_TRUE(mesh.triangles == o.triangles);
        }
        ++compared;
    }
    for (const auto& [name, why] : refused) std::printf("refused %s: %s\n", name.c_str(), why.c_str());
    std::printf("%zu of %zu files read as CGAL reads them\n", compared, files.size());
    EXPECT_EQ(refused.size(), 2u);  // b9.ply (a point set) and prim.off (a face after its count)
}

}  // namespace
}  // namespace uos::test
