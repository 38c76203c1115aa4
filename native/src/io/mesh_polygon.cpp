#include "io/mesh_file_readers.h"

#include "uos/core/error.h"

namespace uos::detail {

void add_polygon(TriangleMesh& mesh, const std::vector<long long>& corners, const std::string& where) {
    if (corners.size() < 3)
        throw Error(where + "a face needs at least 3 corners, this one has " + std::to_string(corners.size()));
    const auto n = static_cast<long long>(mesh.vertices.size());
    for (long long c : corners)
        if (c < 0 || c >= n)
            throw Error(where + "the face uses vertex " + std::to_string(c) + " but there are " + std::to_string(n) +
                        " vertices (numbered from 0)");
    for (std::size_t k = 1; k + 1 < corners.size(); ++k)
        mesh.triangles.push_back({std::uint32_t(corners[0]), std::uint32_t(corners[k]), std::uint32_t(corners[k + 1])});
}

}  // namespace uos::detail
