#include "uos/io/mesh_io.h"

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

#include "io/mesh_file_readers.h"
#include "uos/core/error.h"
#include "uos/core/output_path.h"

namespace uos {

const std::vector<std::string>& mesh_file_extensions() {
    static const std::vector<std::string> extensions{".obj", ".off", ".ply", ".stl", ".gltf",
                                                     ".glb",  ".fbx", ".dae", ".3ds"};
    return extensions;
}

TriangleMesh read_mesh(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(path + ": no such file");
    if (fs::is_directory(path, ec)) throw Error(path + ": is a directory, not a mesh file");
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    const auto& known = mesh_file_extensions();
    if (std::find(known.begin(), known.end(), ext) == known.end()) {
        std::string list;
        for (const auto& e : known) list += (list.empty() ? "" : " ") + e;
        throw Error(path + ": unsupported mesh format '" + ext + "' (use " + list + ")");
    }

    // The readers of the four simple formats are the library's own: CGAL's crash on some
    // valid files (integer PLY coordinates) and drop data without a word (a face count that
    // is too small, bad OBJ faces). Scene formats need node transforms and units: Assimp.
    TriangleMesh mesh = ext == ".off"   ? detail::read_off_mesh(path)
                        : ext == ".obj" ? detail::read_obj_mesh(path)
                        : ext == ".stl" ? detail::read_stl_mesh(path)
                        : ext == ".ply" ? detail::read_ply_mesh(path)
                                        : detail::read_assimp_mesh(path);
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
