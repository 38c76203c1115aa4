#include "uos/io/point_cloud_io.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Point_set_3.h>
#include <CGAL/Point_set_3/IO.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/file_replace.h"
#include "io/ply_header.h"
#include "io/ply_values.h"
#include "io/text_words.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using DoublePoint = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
using PointSet = CGAL::Point_set_3<DoublePoint>;

using detail::PlyElement;
using detail::PlyHeader;

/// Words of a header comment that starts with @p key, parsed as @p n finite numbers.
/// Returns false when the comment is about something else.
bool comment_numbers(const std::string& path, const std::string& comment, const std::string& key, std::size_t n,
                     std::vector<double>& values) {
    std::istringstream words(comment);
    std::string w;
    if (!(words >> w) || w != key) return false;
    values.clear();
    double v;
    while (words >> w) {
        if (!detail::parse_finite(w, v))
            throw Error(path + ": 'comment " + comment + "': '" + w + "' is not a finite number");
        values.push_back(v);
    }
    if (values.size() != n)
        throw Error(path + ": 'comment " + comment + "' should give " + std::to_string(n) +
                    (n == 1 ? " number" : " numbers"));
    return true;
}

std::string point_name(std::size_t i) { return "point " + std::to_string(i); }

/// @p d / |d| without overflow or underflow (a normal of 1e200 squares to infinity and would
/// become zero); zero when @p d is zero or not finite.
Vec3 unit_or_zero(const Vec3& d) {
    if (!d.allFinite()) return Vec3::Zero();
    const double m = d.cwiseAbs().maxCoeff();
    if (!(m > 0.0)) return Vec3::Zero();
    const Vec3 s = d / m;
    return s / s.norm();
}

std::string g17(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

}  // namespace

bool is_point_cloud_ply(const std::string& path) {
    const PlyHeader h = detail::read_ply_header(path);
    const PlyElement* v = h.vertices();
    if (!v || v->count == 0) return false;
    const PlyElement* f = h.element("face", "faces");
    if (f && f->count > 0) return false;
    return v->property("radius") == nullptr;
}

RangeScan read_point_cloud(const std::string& path) {
    const PlyHeader h = detail::read_ply_header(path);
    const PlyElement* vertex = h.vertices();
    if (!vertex || vertex->count == 0) throw Error(path + ": holds no points (no vertices in the PLY header)");
    for (const char* c : {"x", "y", "z"})
        if (!vertex->property(c))
            throw Error(path + ": the PLY vertices have no '" + c + "' property (x, y and z are needed)");
    auto triple = [&](const char* a, const char* b, const char* c) {
        const int present = (vertex->property(a) != nullptr) + (vertex->property(b) != nullptr) +
                            (vertex->property(c) != nullptr);
        if (present == 0) return false;
        if (present != 3)
            throw Error(path + ": the vertices have some but not all of " + a + ", " + b + " and " + c);
        return true;
    };
    const bool has_normals = triple("nx", "ny", "nz");
    const bool has_views = triple("view_x", "view_y", "view_z");

    // The header comments: the scanner position and the spacing.
    bool has_scanner = false, has_spacing = false;
    Vec3 scanner = Vec3::Zero();
    double spacing = 0.0;
    std::vector<double> numbers;
    for (const std::string& c : h.comments) {
        if (comment_numbers(path, c, "scanner_position", 3, numbers)) {
            if (has_scanner)
                throw Error(path + ": two scanner_position comments (a file holds one scan: one file per scanner)");
            has_scanner = true;
            scanner = Vec3(numbers[0], numbers[1], numbers[2]);
        } else if (comment_numbers(path, c, "scan_spacing", 1, numbers)) {
            if (has_spacing) throw Error(path + ": two scan_spacing comments");
            if (!(numbers[0] > 0.0))
                throw Error(path + ": 'comment " + c + "': the spacing should be greater than 0");
            has_spacing = true;
            spacing = numbers[0];
        }
    }
    if (!has_scanner && !has_views && !has_normals)
        throw Error(path +
                    ": the points say nothing of where they were seen from: give nx ny nz normals, view_x view_y "
                    "view_z directions or a 'comment scanner_position X Y Z' header line");

    // Any numeric types, checked against the file (counts, finite values, nothing left over).
    std::vector<std::string> names = {"x", "y", "z"};
    if (!has_scanner && has_views) names.insert(names.end(), {"view_x", "view_y", "view_z"});
    else if (!has_scanner) names.insert(names.end(), {"nx", "ny", "nz"});
    const auto values = detail::read_ply_values(path, h, *vertex, names);
    const std::size_t n = values[0].size();
    if (n == 0) throw Error(path + ": holds no points");

    RangeScan scan;
    scan.spacing = spacing;
    scan.points.reserve(n);
    for (std::size_t i = 0; i < n; ++i) scan.points.emplace_back(values[0][i], values[1][i], values[2][i]);
    scan.directions.resize(n);
    scan.view.assign(n, -1);

    if (has_scanner) {
        // A scanner position wins over per-point directions (they would only restate it).
        ScanView v;
        v.has_position = true;
        v.position = scanner;
        scan.views.push_back(v);
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3 d = scanner - scan.points[i];
            if (!d.allFinite())
                throw Error(path + ": " + point_name(i) + " is too far from the scanner position (beyond 1e308)");
            const Vec3 u = unit_or_zero(d);
            if (u.isZero()) throw Error(path + ": " + point_name(i) + " is at the scanner position");
            scan.directions[i] = u;
            scan.view[i] = 0;
        }
    } else if (has_views) {
        // View directions win over normals; equal directions (bit for bit) are one view.
        const std::vector<double>&dx = values[3], &dy = values[4], &dz = values[5];
        std::map<std::array<std::uint64_t, 3>, std::int32_t> index;
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3 d(dx[i], dy[i], dz[i]);
            if (!d.allFinite())
                throw Error(path + ": the view direction of " + point_name(i) + " has a NaN or infinite value");
            const Vec3 u = unit_or_zero(d);
            if (u.isZero()) throw Error(path + ": the view direction of " + point_name(i) + " is zero");
            std::array<std::uint64_t, 3> key;
            std::memcpy(&key[0], &dx[i], 8);
            std::memcpy(&key[1], &dy[i], 8);
            std::memcpy(&key[2], &dz[i], 8);
            auto [it, added] = index.emplace(key, static_cast<std::int32_t>(scan.views.size()));
            if (added) {
                ScanView v;
                v.direction = u;
                scan.views.push_back(v);
            }
            scan.view[i] = it->second;
            scan.directions[i] = scan.views[static_cast<std::size_t>(it->second)].direction;
        }
    } else {
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3 u = unit_or_zero(Vec3(values[3][i], values[4][i], values[5][i]));
            if (u.isZero()) throw Error(path + ": the normal of " + point_name(i) + " is zero");
            scan.directions[i] = u;
        }
    }
    // Everything validate_scan checks has been checked (calling it would normalise the unit
    // directions again, which can move their last bit away from their view's direction).
    return scan;
}

void write_point_cloud(const std::string& path, const RangeScan& input, bool ascii) {
    const std::string nothing = "; nothing written";
    RangeScan scan = input;
    validate_scan(scan, path);
    const std::size_t n = scan.size();
    if (n == 0) throw Error(path + ": the scan holds no points" + nothing);
    if (!std::isfinite(scan.spacing)) throw Error(path + ": the spacing is not finite" + nothing);

    // What the file can say: normals only, orthographic views, or one scanner.
    std::vector<char> used(scan.views.size(), 0);
    std::size_t free_points = 0, first_free = 0, first_viewed = 0, used_count = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (scan.view[i] < 0) {
            if (free_points++ == 0) first_free = i;
        } else {
            if (used_count++ == 0) first_viewed = i;
            used[static_cast<std::size_t>(scan.view[i])] = 1;
        }
    }
    std::size_t used_views = 0, used_scanners = 0, scanner = 0;
    for (std::size_t k = 0; k < used.size(); ++k)
        if (used[k]) {
            ++used_views;
            if (scan.views[k].has_position) {
                ++used_scanners;
                scanner = k;
            }
        }
    enum class Kind { normals, orthographic, scanner } kind;
    if (free_points == n) {
        kind = Kind::normals;
    } else if (free_points > 0) {
        throw Error(path + ": " + point_name(first_free) + " has no view but " + point_name(first_viewed) +
                    " has one: a point-cloud PLY holds either normals (no views) or views, so write the points "
                    "without a view to a separate file" + nothing);
    } else if (used_scanners > 0) {
        if (used_scanners > 1)
            throw Error(path + ": the scan has " + std::to_string(used_scanners) +
                        " scanner positions: a PLY file holds one scanner, so write one file per scanner" + nothing);
        if (used_views > 1)
            throw Error(path + ": the scan mixes a scanner position with " + std::to_string(used_views - 1) +
                        " orthographic view(s): a PLY file holds one scanner and nothing else, so write one file "
                        "per scanner" + nothing);
        kind = Kind::scanner;
    } else {
        kind = Kind::orthographic;
    }

    // The directions the file will give back must be the scan's.
    std::vector<Vec3> unit(scan.views.size(), Vec3::Zero());
    if (kind == Kind::orthographic) {
        for (std::size_t k = 0; k < used.size(); ++k) {
            if (!used[k]) continue;
            const double len = scan.views[k].direction.norm();
            if (!(len > 0.0)) throw Error(path + ": orthographic view " + std::to_string(k) + " has a zero direction" + nothing);
            unit[k] = scan.views[k].direction / len;
        }
    }
    const Vec3 position = kind == Kind::scanner ? scan.views[scanner].position : Vec3::Zero();
    for (std::size_t i = 0; i < n && kind != Kind::normals; ++i) {
        Vec3 expected;
        if (kind == Kind::scanner) {
            const Vec3 d = position - scan.points[i];
            if (!(d.norm() > 0.0)) throw Error(path + ": " + point_name(i) + " is at the scanner position" + nothing);
            expected = d.normalized();
        } else {
            expected = unit[static_cast<std::size_t>(scan.view[i])];
        }
        if ((scan.directions[i] - expected).norm() > 1e-6)
            throw Error(path + ": the direction of " + point_name(i) + " is not the direction towards its " +
                        (kind == Kind::scanner ? "scanner" : "view") + " " + std::to_string(scan.view[i]) + nothing);
    }

    PointSet ps;
    ps.reserve(n);
    std::string comments;
    std::array<PointSet::Property_map<float>, 3> dir;
    if (kind != Kind::scanner) {
        const char* names[2][3] = {{"nx", "ny", "nz"}, {"view_x", "view_y", "view_z"}};
        for (int c = 0; c < 3; ++c) dir[std::size_t(c)] = ps.add_property_map<float>(names[kind == Kind::orthographic][c], 0.f).first;
    } else {
        comments += "scanner_position " + g17(position.x()) + " " + g17(position.y()) + " " + g17(position.z()) + "\n";
    }
    if (scan.spacing > 0.0) comments += "scan_spacing " + g17(scan.spacing) + "\n";
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3& p = scan.points[i];
        auto it = ps.insert(DoublePoint(p.x(), p.y(), p.z()));
        if (kind == Kind::scanner) continue;
        const Vec3& d = kind == Kind::orthographic ? unit[static_cast<std::size_t>(scan.view[i])] : scan.directions[i];
        for (int c = 0; c < 3; ++c) dir[std::size_t(c)][*it] = static_cast<float>(d[c]);
    }

    detail::replace_file(path, OutputKind::PointCloud, [&](std::ofstream& os) {
        if (ascii) {
            CGAL::IO::set_ascii_mode(os);
            return CGAL::IO::write_PLY(os, ps, comments, CGAL::parameters::stream_precision(17));
        }
        CGAL::IO::set_binary_mode(os);
        return CGAL::IO::write_PLY(os, ps, comments);
    });
}

}  // namespace uos
