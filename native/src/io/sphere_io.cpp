#include "uos/io/sphere_io.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Point_set_3.h>
#include <CGAL/Point_set_3/IO.h>
#include <CGAL/Simple_cartesian.h>

#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "core/file_replace.h"
#include "core/number_text.h"
#include "io/ply_header.h"
#include "io/ply_values.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using FloatPoint = CGAL::Simple_cartesian<float>::Point_3;

}  // namespace

void write_spheres(const std::string& path, const SphereSet& spheres, bool ascii) {
    for (Eigen::Index i = 0; i < spheres.radii.size(); ++i) {
        if (!spheres.centers.row(i).allFinite() || !std::isfinite(spheres.radii[i]))
            throw Error(path + ": sphere " + std::to_string(i) + " has a NaN or infinite value; nothing written");
        if (spheres.radii[i] < 0)
            throw Error(path + ": sphere " + std::to_string(i) + " has a negative radius; nothing written");
        // The file holds floats: a larger value would be written as inf, which no reader takes.
        const double values[4] = {spheres.centers(i, 0), spheres.centers(i, 1), spheres.centers(i, 2), spheres.radii[i]};
        for (int k = 0; k < 4; ++k)
            if (std::abs(values[k]) > double(std::numeric_limits<float>::max()))
                throw Error(path + ": sphere " + std::to_string(i) + " has a value beyond the range of a float (" +
                            "xyzr"[k] + " = " + detail::number_text(values[k]) + "); nothing written");
    }
    CGAL::Point_set_3<FloatPoint> ps;
    ps.reserve(spheres.size());
    auto radius = ps.add_property_map<float>("radius", 0.f).first;
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const auto row = spheres.centers.row(static_cast<Eigen::Index>(i));
        auto it = ps.insert(FloatPoint(float(row(0)), float(row(1)), float(row(2))));
        radius[*it] = static_cast<float>(spheres.radii[static_cast<Eigen::Index>(i)]);
    }
    detail::replace_file(path, OutputKind::Spheres, [&](std::ofstream& os) {
        if (ascii) {
            CGAL::IO::set_ascii_mode(os);
            return CGAL::IO::write_PLY(os, ps, CGAL::parameters::stream_precision(9));
        }
        CGAL::IO::set_binary_mode(os);
        return CGAL::IO::write_PLY(os, ps);
    });
}

SphereSet read_spheres(const std::string& path) {
    // The header first, then the values of x, y, z and radius of any numeric type (CGAL's
    // reader crashes on a property before any element and on integer coordinates, and takes
    // a missing z for 0).
    const detail::PlyHeader h = detail::read_ply_header(path);
    const detail::PlyElement* vertex = h.vertices();
    if (!vertex) throw Error(path + ": the PLY file has no vertex element (one vertex per sphere)");
    for (const char* name : {"x", "y", "z", "radius"})
        if (!vertex->property(name))
            throw Error(path + ": the PLY vertices have no '" + name + "' property (x, y, z and radius are needed)");
    const auto values = detail::read_ply_values(path, h, *vertex, {"x", "y", "z", "radius"});
    std::vector<Vec3> centers(values[0].size());
    for (std::size_t k = 0; k < centers.size(); ++k) centers[k] = Vec3(values[0][k], values[1][k], values[2][k]);
    const std::vector<double>& radii = values[3];
    for (std::size_t k = 0; k < radii.size(); ++k)
        if (radii[k] < 0) throw Error(path + ": sphere " + std::to_string(k) + " has a negative radius");
    return make_sphere_set(centers, radii);
}

}  // namespace uos
