#include "uos/convert/internal/fast_winding_number.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "uos/core/error.h"

namespace uos {
namespace {

constexpr double kInv4Pi = 0.25 / M_PI;
constexpr std::uint32_t kLeafSize = 8;

}  // namespace

double triangle_solid_angle(const Vec3& va, const Vec3& vb, const Vec3& vc, const Vec3& q) {
    const Vec3 a = va - q, b = vb - q, c = vc - q;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double det = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    // On the triangle's plane (or degenerate): 0, the mean of the two one-sided limits, so
    // points on a surface get w = 1/2 and do not count as inside.
    if (det == 0.0) return 0.0;
    return 2.0 * std::atan2(det, den);
}

double winding_number_exact(const TriangleMesh& mesh, const Vec3& q) {
    double sum = 0;
    for (const auto& t : mesh.triangles)
        sum += triangle_solid_angle(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]], q);
    return sum * kInv4Pi;
}

FastWindingNumber::FastWindingNumber(const TriangleMesh& mesh, double beta) : beta_(beta) {
    if (!(beta > 1.0) || !std::isfinite(beta))
        throw Error("winding number: accuracy beta must be a number above 1, got " + std::to_string(beta));
    triangles_.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
        const Vec3 &a = mesh.vertices.at(t[0]), &b = mesh.vertices.at(t[1]), &c = mesh.vertices.at(t[2]);
        if ((b - a).cross(c - a).squaredNorm() > 0) triangles_.push_back({a, b, c});
    }
    if (triangles_.empty()) return;
    std::vector<Vec3> centroids(triangles_.size());
    for (std::size_t i = 0; i < triangles_.size(); ++i)
        centroids[i] = (triangles_[i].a + triangles_[i].b + triangles_[i].c) / 3.0;
    nodes_.reserve(2 * triangles_.size() / kLeafSize + 2);
    build(0, std::uint32_t(triangles_.size()), centroids);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nodes_.size(), 64), [&](const auto& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) fill_moments(nodes_[i]);
    });
}

std::int32_t FastWindingNumber::build(std::uint32_t begin, std::uint32_t end, std::vector<Vec3>& centroids) {
    const auto index = std::int32_t(nodes_.size());
    nodes_.emplace_back();
    nodes_[index].begin = begin;
    nodes_[index].end = end;
    if (end - begin <= kLeafSize) return index;
    Vec3 lo = centroids[begin], hi = centroids[begin];
    for (std::uint32_t i = begin; i < end; ++i) {
        lo = lo.cwiseMin(centroids[i]);
        hi = hi.cwiseMax(centroids[i]);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    // Median split: sort an index range, then permute triangles and centroids alike.
    std::vector<std::uint32_t> order(end - begin);
    std::iota(order.begin(), order.end(), begin);
    const std::uint32_t mid = (end - begin) / 2;
    std::nth_element(order.begin(), order.begin() + mid, order.end(),
                     [&](std::uint32_t x, std::uint32_t y) { return centroids[x][axis] < centroids[y][axis]; });
    std::vector<Triangle> tris(order.size());
    std::vector<Vec3> cents(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        tris[i] = triangles_[order[i]];
        cents[i] = centroids[order[i]];
    }
    std::copy(tris.begin(), tris.end(), triangles_.begin() + begin);
    std::copy(cents.begin(), cents.end(), centroids.begin() + begin);
    const std::int32_t left = build(begin, begin + mid, centroids);
    const std::int32_t right = build(begin + mid, end, centroids);
    nodes_[index].left = left;
    nodes_[index].right = right;
    return index;
}

void FastWindingNumber::fill_moments(Node& node) const {
    double area = 0;
    Vec3 weighted = Vec3::Zero();
    for (std::uint32_t i = node.begin; i < node.end; ++i) {
        const auto& t = triangles_[i];
        const double a = 0.5 * (t.b - t.a).cross(t.c - t.a).norm();
        area += a;
        weighted += a * (t.a + t.b + t.c) / 3.0;
    }
    node.center = area > 0 ? Vec3(weighted / area) : triangles_[node.begin].a;
    const Vec3& p = node.center;
    for (std::uint32_t i = node.begin; i < node.end; ++i) {
        const auto& t = triangles_[i];
        const Vec3 an = 0.5 * (t.b - t.a).cross(t.c - t.a);  // area * unit normal
        const double a = an.norm();
        const Vec3 ya = t.a - p, yb = t.b - p, yc = t.c - p, ybar = (ya + yb + yc) / 3.0;
        node.radius = std::max({node.radius, ya.norm(), yb.norm(), yc.norm()});
        node.dipole += an;
        node.first += an * ybar.transpose();
        // Integral over the triangle of y y^T: a/12 (sum of vertex outer products + 9 ybar ybar^T).
        if (a > 0) {
            const Eigen::Matrix3d moment =
                (ya * ya.transpose() + yb * yb.transpose() + yc * yc.transpose() + 9.0 * ybar * ybar.transpose()) /
                12.0;
            for (int k = 0; k < 3; ++k) node.second[k] += an[k] * moment;
        }
    }
}

double FastWindingNumber::far_field(const Node& node, const Vec3& q) const {
    const Vec3 r = node.center - q;
    const double r2 = r.squaredNorm(), inv_r = 1.0 / std::sqrt(r2);
    const double inv_r3 = inv_r / r2, inv_r5 = inv_r3 / r2, inv_r7 = inv_r5 / r2;
    // Taylor terms of (x - q) / |x - q|^3 about the centre, integrated against n dA.
    double w = node.dipole.dot(r) * inv_r3;
    w += node.first.trace() * inv_r3 - 3.0 * r.dot(node.first * r) * inv_r5;
    double sr = 0, rtr = 0, rsr = 0;
    for (int i = 0; i < 3; ++i) {
        const Vec3 si_r = node.second[i] * r;
        sr += si_r[i];
        rtr += r[i] * node.second[i].trace();
        rsr += r[i] * r.dot(si_r);
    }
    w += 0.5 * (-3.0 * (2.0 * sr + rtr) * inv_r5 + 15.0 * rsr * inv_r7);
    return w * kInv4Pi;
}

double FastWindingNumber::operator()(const Vec3& q, double beta) const {
    if (nodes_.empty()) return 0.0;
    double sum = 0;  // far field in w units, near field in steradians
    double near = 0;
    std::int32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& node = nodes_[stack[--top]];
        const double d2 = (q - node.center).squaredNorm();
        const double reach = beta * node.radius;
        if (d2 > reach * reach) {
            sum += far_field(node, q);
        } else if (node.left < 0) {
            for (std::uint32_t i = node.begin; i < node.end; ++i) {
                const auto& t = triangles_[i];
                near += triangle_solid_angle(t.a, t.b, t.c, q);
            }
        } else {
            stack[top++] = node.left;
            stack[top++] = node.right;
        }
    }
    return sum + near * kInv4Pi;
}

std::vector<double> FastWindingNumber::evaluate(const std::vector<Vec3>& points) const {
    std::vector<double> w(points.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 256), [&](const auto& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) w[i] = (*this)(points[i]);
    });
    return w;
}

}  // namespace uos
