#include "uos/mesh_io.h"

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "uos/error.h"
#include "uos/output_path.h"

namespace uos {
namespace {

/// CGAL's STL reader merges equal points, and a NaN compares equal to anything, so NaN
/// corners would vanish silently: look for them in the file itself first.
void reject_non_finite_stl(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::uint32_t count = 0;
    if (bytes.size() >= 84) std::memcpy(&count, bytes.data() + 80, 4);
    if (bytes.size() >= 84 && bytes.size() == 84 + 50 * std::size_t(count)) {  // binary
        for (std::size_t t = 0; t < count; ++t)
            for (int k = 0; k < 9; ++k) {
                float x;
                std::memcpy(&x, bytes.data() + 84 + 50 * t + 12 + 4 * k, 4);
                if (!std::isfinite(x))
                    throw Error(path + ": triangle " + std::to_string(t) + " has a NaN or infinite coordinate");
            }
        return;
    }
    std::istringstream lines(bytes);
    std::string line;
    for (std::size_t n = 1; std::getline(lines, line); ++n) {
        std::string low(line);
        std::transform(low.begin(), low.end(), low.begin(), [](unsigned char c) { return std::tolower(c); });
        if (low.find("vertex") != std::string::npos &&
            (low.find("nan") != std::string::npos || low.find("inf") != std::string::npos))
            throw Error(path + ": line " + std::to_string(n) + " has a NaN or infinite coordinate");
    }
}

}  // namespace

TriangleMesh read_mesh(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(path + ": no such file");
    if (fs::is_directory(path, ec)) throw Error(path + ": is a directory, not a mesh file");
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")
        throw Error(path + ": unsupported mesh format '" + ext + "' (use .obj, .off, .ply or .stl)");

    if (ext == ".stl") reject_non_finite_stl(path);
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

void write_mesh(const std::string& path, const TriangleMesh& mesh) {
    namespace fs = std::filesystem;
    check_output_path(path, OutputKind::Mesh);  // the extension picks the format
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    using P = CGAL::Simple_cartesian<double>::Point_3;
    std::vector<P> points;
    points.reserve(mesh.vertices.size());
    for (const Vec3& v : mesh.vertices) points.emplace_back(v.x(), v.y(), v.z());
    std::vector<std::array<std::size_t, 3>> faces;
    faces.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) faces.push_back({t[0], t[1], t[2]});
    // CGAL's writers by path, the ones CGAL::IO::write_polygon_soup picks by the extension
    // (the temporary file's name has none of ours).
    replace_output_file(path, OutputKind::Mesh, [&](const std::string& temp) {
        const auto np = CGAL::parameters::stream_precision(9);
        try {
            if (ext == ".obj") return CGAL::IO::write_OBJ(temp, points, faces, np);
            if (ext == ".off") return CGAL::IO::write_OFF(temp, points, faces, np);
            if (ext == ".stl") return CGAL::IO::write_STL(temp, points, faces, np);
            return CGAL::IO::write_PLY(temp, points, faces, np);
        } catch (const std::exception&) {
            return false;
        }
    });
}

}  // namespace uos
