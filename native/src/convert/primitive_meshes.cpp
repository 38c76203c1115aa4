// Primitive solids as triangle meshes: boxes directly, round solids as surfaces of revolution.
#include "uos/convert/internal/primitive_meshes.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "uos/core/error.h"

namespace uos {
namespace {

void require_positive(double v, const char* what, const char* shape) {
    if (!(std::isfinite(v) && v > 0))
        throw Error(std::string(shape) + ": the " + what + " must be positive and finite, got " + std::to_string(v));
}

void require_segments(int segments, const char* shape) {
    if (segments < 3) throw Error(std::string(shape) + ": at least 3 segments, got " + std::to_string(segments));
}

/// The surface of revolution about z of @p profile, (radius, z) pairs from bottom to top,
/// whose first and last points lie on the axis (radius 0: the poles). Rings are joined by
/// quads, the poles by fans, each triangle counter-clockwise seen from outside.
TriangleMesh revolve(const std::vector<std::pair<double, double>>& profile, int segments) {
    TriangleMesh m;
    const auto n = static_cast<std::uint32_t>(segments);
    m.vertices.emplace_back(0.0, 0.0, profile.front().second);  // bottom pole: vertex 0
    for (std::size_t k = 1; k + 1 < profile.size(); ++k)
        for (std::uint32_t j = 0; j < n; ++j) {
            const double t = 2.0 * M_PI * double(j) / double(n);
            m.vertices.emplace_back(profile[k].first * std::cos(t), profile[k].first * std::sin(t), profile[k].second);
        }
    const auto rings = static_cast<std::uint32_t>(profile.size() - 2);
    const auto top = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.emplace_back(0.0, 0.0, profile.back().second);
    auto ring = [n](std::uint32_t r, std::uint32_t j) { return 1 + r * n + j % n; };
    for (std::uint32_t j = 0; j < n; ++j) {
        m.triangles.push_back({0, ring(0, j + 1), ring(0, j)});
        for (std::uint32_t r = 0; r + 1 < rings; ++r) {
            m.triangles.push_back({ring(r, j), ring(r, j + 1), ring(r + 1, j)});
            m.triangles.push_back({ring(r, j + 1), ring(r + 1, j + 1), ring(r + 1, j)});
        }
        m.triangles.push_back({top, ring(rings - 1, j), ring(rings - 1, j + 1)});
    }
    return m;
}

/// (radius, z) of a half circle of @p radius about z = @p z0 from angle @p from to @p to
/// (-pi/2 is the bottom pole) in @p steps steps, both ends included.
void arc(std::vector<std::pair<double, double>>& profile, double radius, double z0, double from, double to,
         int steps) {
    for (int k = 0; k <= steps; ++k) {
        const double a = from + (to - from) * double(k) / double(steps);
        // The poles exactly on the axis: cos(pi/2) is not quite 0.
        const double r = (a == -M_PI / 2 || a == M_PI / 2) ? 0.0 : radius * std::cos(a);
        profile.emplace_back(r, z0 + radius * std::sin(a));
    }
}

/// The factor k >= 1 by which the round profile's offsets from the core (the axis segment
/// from z = -@p half to z = @p half) must grow for every face of revolve(@p profile) to lie
/// at least @p radius from the core: then the polyhedron holds the solid of the points within
/// @p radius of the core. A face of unit normal n through vertex v is n.v - |n_z| half from
/// the segment (the segment's support in the direction n).
double circumscribe_factor(const std::vector<std::pair<double, double>>& profile, int segments, double radius,
                           double half) {
    const TriangleMesh m = revolve(profile, segments);
    double nearest = radius;
    for (const auto& t : m.triangles) {
        const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
        const Vec3 n = (b - a).cross(c - a).normalized();
        nearest = std::min(nearest, n.dot(a) - std::abs(n.z()) * half);
    }
    return radius / nearest;
}

/// @p profile (on circles of @p radius about z = -@p half below the middle and z = @p half
/// above it) pushed outwards about those centres until revolve(profile) circumscribes the solid.
std::vector<std::pair<double, double>> circumscribed(std::vector<std::pair<double, double>> profile, int segments,
                                                     double radius, double half) {
    const double k = circumscribe_factor(profile, segments, radius, half);
    for (auto& [r, z] : profile) {
        const double centre = z < 0 ? -half : half;
        r *= k;
        z = centre + k * (z - centre);
    }
    return profile;
}

}  // namespace

TriangleMesh box_mesh(const Vec3& sizes) {
    for (int i = 0; i < 3; ++i) require_positive(sizes[i], "size", "box");
    TriangleMesh m;
    for (int i = 0; i < 8; ++i)  // vertex i has x, y, z from its bits 0, 1, 2
        m.vertices.emplace_back((i & 1 ? 0.5 : -0.5) * sizes.x(), (i & 2 ? 0.5 : -0.5) * sizes.y(),
                                (i & 4 ? 0.5 : -0.5) * sizes.z());
    m.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                   {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
    return m;
}

TriangleMesh cylinder_mesh(double radius, double length, int segments) {
    require_positive(radius, "radius", "cylinder");
    require_positive(length, "length", "cylinder");
    require_segments(segments, "cylinder");
    const double h = 0.5 * length;
    // The side's faces touch the circle of radius at their middles: the caps stay exact.
    const double outer = radius / std::cos(M_PI / double(segments));
    return revolve({{0.0, -h}, {outer, -h}, {outer, h}, {0.0, h}}, segments);
}

TriangleMesh sphere_mesh(double radius, int segments) {
    require_positive(radius, "radius", "sphere");
    require_segments(segments, "sphere");
    std::vector<std::pair<double, double>> profile;
    arc(profile, radius, 0.0, -M_PI / 2, M_PI / 2, std::max(2, segments / 2));
    return revolve(circumscribed(std::move(profile), segments, radius, 0.0), segments);
}

TriangleMesh capsule_mesh(double radius, double length, int segments) {
    require_positive(radius, "radius", "capsule");
    if (!(std::isfinite(length) && length >= 0))
        throw Error("capsule: the length must be finite and at least 0, got " + std::to_string(length));
    require_segments(segments, "capsule");
    const int quarter = std::max(1, segments / 4);
    std::vector<std::pair<double, double>> profile;
    arc(profile, radius, -0.5 * length, -M_PI / 2, 0.0, quarter);
    if (length == 0) profile.pop_back();  // one equator, not two at the same place
    arc(profile, radius, 0.5 * length, 0.0, M_PI / 2, quarter);
    return revolve(circumscribed(std::move(profile), segments, radius, 0.5 * length), segments);
}

}  // namespace uos
