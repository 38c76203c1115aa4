// libFuzzer target: uos::read_mesh on a .stl file (the library's STL reader, stl_reader.cpp).
#include "fuzz_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return uos_fuzz::fuzz_mesh(data, size, ".stl");
}
