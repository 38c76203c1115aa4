#include "uos/mesh_io.h"

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <vector>

#include "uos/error.h"

namespace uos {

TriangleMesh read_mesh(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(path + ": no such file");
    if (fs::is_directory(path, ec)) throw Error(path + ": is a directory, not a mesh file");
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")
        throw Error(path + ": unsupported mesh format '" + ext + "' (use .obj, .off, .ply or .stl)");

    using Point = CGAL::Simple_cartesian<double>::Point_3;
    std::vector<Point> points;
    std::vector<std::vector<std::size_t>> polygons;
    bool ok = false;
    try {
        ok = CGAL::IO::read_polygon_soup(path, points, polygons);
    } catch (const std::exception& e) {
        throw Error(path + ": cannot read mesh: " + e.what());
    }
    if (!ok) throw Error(path + ": cannot read mesh (not a valid " + ext.substr(1) + " file?)");

    TriangleMesh mesh;
    mesh.vertices.reserve(points.size());
    for (const auto& p : points) mesh.vertices.emplace_back(p.x(), p.y(), p.z());
    for (const auto& poly : polygons) {
        if (poly.size() < 3) continue;  // points and edges carry no volume
        for (std::size_t k = 1; k + 1 < poly.size(); ++k)
            mesh.triangles.push_back({static_cast<std::uint32_t>(poly[0]),
                                      static_cast<std::uint32_t>(poly[k]),
                                      static_cast<std::uint32_t>(poly[k + 1])});
    }
    validate_mesh(mesh, path);
    return mesh;
}

}  // namespace uos
