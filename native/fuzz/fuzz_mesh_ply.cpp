// libFuzzer target: uos::read_mesh on a .ply file (the library's PLY reader, ply_mesh_reader.cpp).
#include "fuzz_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return uos_fuzz::fuzz_mesh(data, size, ".ply");
}
