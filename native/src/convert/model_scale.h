// Private: a change of units, x_working = (x - origin) / factor with a power-of-two factor
// (exact in floating point), for models at scales the routes' libraries do not take. OpenVDB
// refuses a voxel whose volume is under 3e-15 (a side under about 1.4e-5: a 1 mm part in
// metres at resolution 128); CGAL's normals and the ray caster lose faces of models at 1e-9.
// The result is mapped back to model units.
#pragma once
#include <cmath>

#include "uos/convert/convert.h"
#include "uos/core/triangle_mesh.h"

namespace uos::detail {

/// Drop the spheres of @p result smaller than @p min_radius (thesis 3.6), count them in
/// removed_small and histogram the rest (@p bins). @throws uos::Error when none is left.
void apply_min_radius(ConvertResult& result, double min_radius, int bins);

struct ModelScale {
    double factor = 1.0;        ///< model units per working unit
    Vec3 origin = Vec3::Zero();  ///< in model units

    /// Grids (which keep their own origin): identity for voxels from 2^-10 to 2^20; otherwise
    /// the power of two nearest @p voxel.
    static ModelScale for_voxel(double voxel) {
        ModelScale s;
        if (voxel < 0x1p-10 || voxel > 0x1p20) s.factor = std::exp2(std::round(std::log2(voxel)));
        return s;
    }
    /// Points: identity for a box [lo, hi] whose longest side is from 2^-10 to 2^20 and whose
    /// centre is within 2^10 sides of the origin; otherwise the box's centre and the power of
    /// two nearest its longest side.
    static ModelScale for_bounds(const Vec3& lo, const Vec3& hi) {
        ModelScale s;
        const double side = (hi - lo).maxCoeff();
        const Vec3 centre = 0.5 * (lo + hi);
        if (!(side > 0)) return s;
        if (side < 0x1p-10 || side > 0x1p20 || centre.cwiseAbs().maxCoeff() > 0x1p10 * side) {
            s.factor = std::exp2(std::round(std::log2(side)));
            s.origin = centre;
        }
        return s;
    }
    bool identity() const { return factor == 1.0 && origin.isZero(); }

    Vec3 point(const Vec3& p) const { return (p - origin) / factor; }
    TriangleMesh mesh(const TriangleMesh& m) const {
        TriangleMesh out = m;
        for (Vec3& v : out.vertices) v = point(v);
        return out;
    }
    /// The options in working units; the minimum radius is applied after to_model.
    ConvertOptions options(ConvertOptions o) const {
        if (o.voxel_size > 0) o.voxel_size /= factor;
        if (o.shell_thickness > 0) o.shell_thickness /= factor;
        o.min_radius = 0.0;
        return o;
    }
    void to_model(ConvertResult& r) const {
        r.spheres.centers *= factor;
        r.spheres.centers.rowwise() += origin.transpose();
        r.spheres.radii *= factor;
        r.voxel_size *= factor;
        r.shell_thickness *= factor;
        for (Vec3& p : r.boundary_points) p = p * factor + origin;
        for (double& e : r.histogram.edges) e *= factor;
        r.verification.delta *= factor;
        r.verification.spacing *= factor;
    }
    /// A length option in working units (0 and negative values are defaults and flags).
    double length(double l) const { return l > 0 ? l / factor : l; }
};

}  // namespace uos::detail
