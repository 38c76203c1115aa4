// Least-squares transforms between matched points (weighted Kabsch / Umeyama; affine by
// linear least squares).
#include "uos/match/internal/transform_fit.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cmath>
#include <string>

#include "uos/core/error.h"

namespace uos {

Eigen::Matrix3d rotation_part(const Eigen::Matrix4d& t) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(t.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1.0;
    return svd.matrixU() * d * svd.matrixV().transpose();
}

Eigen::Matrix4d fit_transform(const PointArray& src, const PointArray& dst, const Eigen::VectorXd& weights,
                              TransformKind kind, const Eigen::VectorXd* src_radii, const Eigen::VectorXd* dst_radii,
                              const Eigen::Matrix3d* prior) {
    const Eigen::Index n = src.rows();
    if (dst.rows() != n || weights.size() != n)
        throw Error("fit transform: " + std::to_string(n) + " source points, " + std::to_string(dst.rows()) +
                    " targets and " + std::to_string(weights.size()) + " weights (must be equal)");
    if ((src_radii == nullptr) != (dst_radii == nullptr) ||
        (src_radii && (src_radii->size() != n || dst_radii->size() != n)))
        throw Error("fit transform: give both radius arrays, one per point");
    if (!src.allFinite() || !dst.allFinite() || !weights.allFinite())
        throw Error("fit transform: points and weights must be finite");
    if ((weights.array() < 0).any()) throw Error("fit transform: weights must be >= 0");
    const double total = weights.sum();
    if (!(total > 0)) throw Error("fit transform: the weights sum to 0 (no matched points)");

    const Vec3 ms = (src.transpose() * weights) / total, md = (dst.transpose() * weights) / total;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero(), ss = Eigen::Matrix3d::Zero();
    double var_s = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
        const Vec3 a = src.row(i).transpose() - ms, b = dst.row(i).transpose() - md;
        cov.noalias() += weights[i] * b * a.transpose();
        ss.noalias() += weights[i] * a * a.transpose();
        var_s += weights[i] * a.squaredNorm();
    }
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    if (kind == TransformKind::Affine) {
        // dst - md = L (src - ms): L = cov ss^-1, well posed when the points span 3D.
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(ss);
        if (!(eig.eigenvalues()(0) > 1e-12 * std::max(eig.eigenvalues()(2), 1e-300)))
            throw Error("fit transform: an affine fit needs at least 4 matched points not in one plane");
        const Eigen::Matrix3d l = cov * ss.inverse();
        t.topLeftCorner<3, 3>() = l;
        t.topRightCorner<3, 1>() = md - l * ms;
        return t;
    }
    const Eigen::Matrix3d p = prior ? *prior : Eigen::Matrix3d::Identity();
    // The rotation maximising tr(R^T cov) (Kabsch, never a reflection). Where the points
    // leave it open, the one closest to the prior: cov of rank <= 1 (collinear points) only
    // fixes R a = b for its singular vectors a, b (then R is the smallest turn taking P a
    // onto b, times P), and cov = 0 (all at one point) nothing (then R = P).
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Vector3d sv = svd.singularValues();
    Eigen::Matrix3d r;
    if (!(sv[0] > 0)) {
        r = p;
    } else if (!(sv[1] > 1e-9 * sv[0])) {
        const Vec3 from = p * svd.matrixV().col(0), to = svd.matrixU().col(0);
        r = Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix() * p;
    } else {
        Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
        if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1.0;
        r = svd.matrixU() * d * svd.matrixV().transpose();
    }
    double scale = 1.0;
    if (kind == TransformKind::Similarity) {
        // Horn's symmetric scale: the ratio of the spreads (with the radii when given),
        // which noise in the pairing does not shrink as the one-sided fit's would.
        double num = 0.0, den = var_s;
        for (Eigen::Index i = 0; i < n; ++i) num += weights[i] * (dst.row(i).transpose() - md).squaredNorm();
        if (src_radii) {
            num += (weights.array() * dst_radii->array().square()).sum();
            den += (weights.array() * src_radii->array().square()).sum();
        }
        if (!(den > 0)) {
            // One distinct source point and no radii: no spread to scale.
            if (num > 0) throw Error("fit transform: the source points coincide, so no scale fits them");
            num = den = 1.0;
        }
        scale = std::sqrt(num / den);
        if (!(scale > 0)) throw Error("fit transform: the matched points give no positive scale");
    }
    t.topLeftCorner<3, 3>() = scale * r;
    t.topRightCorner<3, 1>() = md - scale * r * ms;
    return t;
}

double transform_scale(const Eigen::Matrix4d& transform) {
    return std::cbrt(std::abs(transform.topLeftCorner<3, 3>().determinant()));
}

SphereSet transform_spheres(const SphereSet& spheres, const Eigen::Matrix4d& transform) {
    SphereSet out;
    const Eigen::Matrix3d l = transform.topLeftCorner<3, 3>();
    const Vec3 t = transform.topRightCorner<3, 1>();
    out.centers = (spheres.centers * l.transpose()).rowwise() + t.transpose();
    out.radii = spheres.radii * transform_scale(transform);
    return out;
}

}  // namespace uos
