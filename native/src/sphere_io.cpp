#include "uos/sphere_io.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Point_set_3.h>
#include <CGAL/Point_set_3/IO.h>
#include <CGAL/Simple_cartesian.h>

#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "file_replace.h"
#include "uos/error.h"

namespace uos {
namespace {

using FloatPoint = CGAL::Simple_cartesian<float>::Point_3;
using DoublePoint = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;

}  // namespace

void write_spheres(const std::string& path, const SphereSet& spheres, bool ascii) {
    for (Eigen::Index i = 0; i < spheres.radii.size(); ++i) {
        if (!spheres.centers.row(i).allFinite() || !std::isfinite(spheres.radii[i]))
            throw Error(path + ": sphere " + std::to_string(i) + " has a NaN or infinite value; nothing written");
        if (spheres.radii[i] < 0)
            throw Error(path + ": sphere " + std::to_string(i) + " has a negative radius; nothing written");
    }
    CGAL::Point_set_3<FloatPoint> ps;
    ps.reserve(spheres.size());
    auto radius = ps.add_property_map<float>("radius", 0.f).first;
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const auto row = spheres.centers.row(static_cast<Eigen::Index>(i));
        auto it = ps.insert(FloatPoint(float(row(0)), float(row(1)), float(row(2))));
        radius[*it] = static_cast<float>(spheres.radii[static_cast<Eigen::Index>(i)]);
    }
    detail::replace_file(path, "sphere file", [&](std::ofstream& os) {
        if (ascii) {
            CGAL::IO::set_ascii_mode(os);
            return CGAL::IO::write_PLY(os, ps, CGAL::parameters::stream_precision(9));
        }
        CGAL::IO::set_binary_mode(os);
        return CGAL::IO::write_PLY(os, ps);
    });
}

SphereSet read_spheres(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
    std::ifstream is(path, std::ios::binary);
    if (!is) throw Error(path + ": cannot open");
    CGAL::Point_set_3<DoublePoint> ps;
    bool ok = false;
    try {
        ok = CGAL::IO::read_PLY(is, ps);
    } catch (const std::exception& e) {
        throw Error(path + ": not a readable PLY file: " + e.what());
    }
    if (!ok) {
        // Say what is wrong when an ascii file holds words where numbers belong (nan, inf).
        std::ifstream text(path);
        std::string line;
        bool body = false, ascii = false;
        for (std::size_t n = 1; std::getline(text, line); ++n) {
            if (!body) {
                if (line.rfind("format ascii", 0) == 0) ascii = true;
                if (line.rfind("end_header", 0) == 0) body = true;
                if (body && !ascii) break;
                continue;
            }
            std::istringstream words(line);
            std::string w;
            while (words >> w) {
                char* end = nullptr;
                std::strtod(w.c_str(), &end);
                const bool finite_number = end && *end == '\0' && w.find_first_of("nNiI") == std::string::npos;
                if (!finite_number)
                    throw Error(path + ": line " + std::to_string(n) + ": '" + w + "' is not a finite number");
            }
        }
        throw Error(path + ": not a readable PLY file");
    }

    std::vector<double> radii(ps.size());
    if (auto rf = ps.property_map<float>("radius"); rf.second) {
        std::size_t k = 0;
        for (auto i : ps) radii[k++] = rf.first[i];
    } else if (auto rd = ps.property_map<double>("radius"); rd.second) {
        std::size_t k = 0;
        for (auto i : ps) radii[k++] = rd.first[i];
    } else {
        throw Error(path + ": the PLY vertices have no float or double 'radius' property");
    }
    std::vector<Vec3> centers;
    centers.reserve(ps.size());
    for (auto i : ps) {
        const auto& p = ps.point(i);
        centers.emplace_back(p.x(), p.y(), p.z());
    }
    for (std::size_t k = 0; k < centers.size(); ++k) {
        if (!centers[k].allFinite() || !std::isfinite(radii[k]))
            throw Error(path + ": sphere " + std::to_string(k) + " has a NaN or infinite value");
        if (radii[k] < 0)
            throw Error(path + ": sphere " + std::to_string(k) + " has a negative radius");
    }
    return make_sphere_set(centers, radii);
}

}  // namespace uos
