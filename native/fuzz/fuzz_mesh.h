/// @file fuzz_mesh.h
/// @brief uos::read_mesh on the fuzzer's bytes as a file of one extension (it picks the
/// format by the extension): fuzz_mesh_off/obj/ply/stl.cpp.
#pragma once
#include <cmath>

#include "fuzz_common.h"
#include "uos/io/mesh_io.h"

namespace uos_fuzz {

inline int fuzz_mesh(const std::uint8_t* data, std::size_t size, const char* ext) {
    static const TempFile file(std::string("mesh") + ext, ext);
    const std::string& path = file.write(data, size);
    uos::TriangleMesh mesh;
    try {
        mesh = uos::read_mesh(path);
    } catch (const uos::Error& e) {
        check_error_text(e, data, size);
        return 0;
    }
    // read_mesh promises a valid mesh: vertices and triangles, finite, indices in range.
    if (mesh.vertices.empty() || mesh.triangles.empty()) finding("read_mesh returned an empty mesh");
    for (const auto& v : mesh.vertices)
        if (!v.allFinite()) finding("read_mesh returned a non-finite vertex");
    for (const auto& t : mesh.triangles)
        for (auto i : t)
            if (i >= mesh.vertices.size()) finding("read_mesh returned a triangle with vertex " + std::to_string(i) +
                                                   " of " + std::to_string(mesh.vertices.size()));
    return 0;
}

}  // namespace uos_fuzz
