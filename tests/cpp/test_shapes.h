// Meshes the tests build: spheres, boxes, open sheets, holes punched into real meshes, soups.
#pragma once
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "uos/core/triangle_mesh.h"

namespace uos::test {

/// A UV sphere of @p rings x @p segments, outward faces; @p rings_kept < rings keeps only
/// the top rings (an open cap: rings_kept = rings / 2 is a hemisphere shell).
inline TriangleMesh uv_sphere(const Vec3& center, double radius, int rings, int segments, int rings_kept = -1) {
    if (rings_kept < 0) rings_kept = rings;
    TriangleMesh m;
    m.vertices.push_back(center + Vec3(0, 0, radius));
    for (int i = 1; i < rings; ++i) {
        const double t = M_PI * i / rings;
        for (int j = 0; j < segments; ++j) {
            const double p = 2 * M_PI * j / segments;
            m.vertices.push_back(center + radius * Vec3(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)));
        }
    }
    m.vertices.push_back(center + Vec3(0, 0, -radius));
    const auto ring = [&](int i, int j) { return std::uint32_t(1 + (i - 1) * segments + (j % segments)); };
    const std::uint32_t bottom = std::uint32_t(m.vertices.size() - 1);
    for (int j = 0; j < segments; ++j) {
        m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
        for (int i = 1; i + 1 < rings && i < rings_kept; ++i) {
            m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
            m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
        }
        if (rings_kept >= rings) m.triangles.push_back({ring(rings - 1, j), bottom, ring(rings - 1, j + 1)});
    }
    return m;
}

/// An n x n grid of squares (2 triangles each) on z = @p z over [-h, h]^2: an open sheet.
inline TriangleMesh square_sheet(double h, int n, double z = 0.0) {
    TriangleMesh m;
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) m.vertices.push_back(Vec3(-h + 2 * h * i / n, -h + 2 * h * j / n, z));
    const auto id = [&](int i, int j) { return std::uint32_t(i * (n + 1) + j); };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    return m;
}

/// The closed axis-aligned box [lo, hi], each face an n x n grid, outward faces.
inline TriangleMesh box_mesh(const Vec3& lo, const Vec3& hi, int n = 4) {
    TriangleMesh m;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            const auto base = std::uint32_t(m.vertices.size());
            for (int i = 0; i <= n; ++i)
                for (int j = 0; j <= n; ++j) {
                    Vec3 p;
                    p[axis] = side ? hi[axis] : lo[axis];
                    p[u] = lo[u] + (hi[u] - lo[u]) * i / n;
                    p[v] = lo[v] + (hi[v] - lo[v]) * j / n;
                    m.vertices.push_back(p);
                }
            const auto id = [&](int i, int j) { return base + std::uint32_t(i * (n + 1) + j); };
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    // (u, v, axis) is right-handed: u x v = +axis, so side 1 keeps the order.
                    std::array<std::uint32_t, 3> a{id(i, j), id(i + 1, j), id(i + 1, j + 1)};
                    std::array<std::uint32_t, 3> b{id(i, j), id(i + 1, j + 1), id(i, j + 1)};
                    if (!side) {
                        std::swap(a[1], a[2]);
                        std::swap(b[1], b[2]);
                    }
                    m.triangles.push_back(a);
                    m.triangles.push_back(b);
                }
        }
    return m;
}

/// @p a and @p b as one mesh (vertices of b appended).
inline TriangleMesh combined(const TriangleMesh& a, const TriangleMesh& b) {
    TriangleMesh m = a;
    const auto n = std::uint32_t(a.vertices.size());
    m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
    for (const auto& t : b.triangles) m.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
    return m;
}

/// @p mesh with about @p fraction of its faces removed in connected patches (each grown by
/// breadth-first search over shared edges from a random face to @p patch_fraction of the faces).
/// @p removed receives the removed faces (as triangles of @p mesh).
inline TriangleMesh punch_holes(const TriangleMesh& mesh, double fraction, unsigned seed,
                                std::vector<std::array<std::uint32_t, 3>>* removed = nullptr,
                                double patch_fraction = 0.01) {
    const std::size_t n = mesh.triangles.size();
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> edge_faces;
    for (std::uint32_t f = 0; f < n; ++f)
        for (int e = 0; e < 3; ++e) {
            auto a = mesh.triangles[f][e], b = mesh.triangles[f][(e + 1) % 3];
            edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
        }
    std::mt19937 rng(seed);
    std::vector<std::uint8_t> gone(n, 0);
    const std::size_t target = std::size_t(fraction * double(n));
    const std::size_t patch = std::max<std::size_t>(1, std::size_t(patch_fraction * double(n)));
    std::size_t count = 0;
    while (count < target) {
        std::uint32_t start = std::uint32_t(rng() % n);
        if (gone[start]) continue;
        std::vector<std::uint32_t> queue{start};
        gone[start] = 1;
        ++count;
        std::size_t grown = 1;
        for (std::size_t q = 0; q < queue.size() && grown < patch && count < target; ++q) {
            const auto f = queue[q];
            for (int e = 0; e < 3 && grown < patch && count < target; ++e) {
                auto a = mesh.triangles[f][e], b = mesh.triangles[f][(e + 1) % 3];
                for (auto g : edge_faces[{std::min(a, b), std::max(a, b)}])
                    if (!gone[g] && grown < patch && count < target) {
                        gone[g] = 1;
                        ++grown;
                        ++count;
                        queue.push_back(g);
                    }
            }
        }
    }
    TriangleMesh out;
    out.vertices = mesh.vertices;
    for (std::size_t f = 0; f < n; ++f) {
        if (!gone[f])
            out.triangles.push_back(mesh.triangles[f]);
        else if (removed)
            removed->push_back(mesh.triangles[f]);
    }
    return out;
}

/// @p mesh as a soup: every triangle with its own three vertices, shuffled, half of them
/// (at random) flipped.
inline TriangleMesh shuffled_flipped_soup(const TriangleMesh& mesh, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<std::array<std::uint32_t, 3>> tris = mesh.triangles;
    std::shuffle(tris.begin(), tris.end(), rng);
    TriangleMesh soup;
    for (auto t : tris) {
        if (rng() % 2) std::swap(t[1], t[2]);
        const auto base = std::uint32_t(soup.vertices.size());
        for (auto v : t) soup.vertices.push_back(mesh.vertices[v]);
        soup.triangles.push_back({base, base + 1, base + 2});
    }
    return soup;
}

}  // namespace uos::test
