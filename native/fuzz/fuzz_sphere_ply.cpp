// libFuzzer target: uos::read_spheres (sphere-set PLY: x, y, z, radius per vertex, any
// numeric type, ascii or binary of either byte order).
#include <cmath>

#include "fuzz_common.h"
#include "uos/io/sphere_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const uos_fuzz::TempFile file("sphere", ".ply");
    const std::string& path = file.write(data, size);
    uos::SphereSet s;
    try {
        s = uos::read_spheres(path);
    } catch (const uos::Error& e) {
        uos_fuzz::check_error_text(e, data, size);
        return 0;
    }
    // read_spheres promises finite centres and finite radii >= 0, one radius per centre.
    if (s.centers.rows() != s.radii.size() || (s.centers.rows() > 0 && s.centers.cols() != 3))
        uos_fuzz::finding("read_spheres returned centres and radii of different lengths");
    if (!s.centers.allFinite() || !s.radii.allFinite()) uos_fuzz::finding("read_spheres returned a non-finite value");
    if (s.radii.size() > 0 && s.radii.minCoeff() < 0) uos_fuzz::finding("read_spheres returned a negative radius");
    return 0;
}
