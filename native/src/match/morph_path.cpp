// Straight and screw-arc paths of sphere centres (thesis 6.4.4).
#include "uos/match/internal/morph_path.h"

#include <Eigen/Geometry>

#include <cmath>

namespace uos {

MorphPath straight_path(const Vec3& from, const Vec3& to) {
    MorphPath p;
    p.center = from;
    const Vec3 d = to - from;
    const double len = d.norm();
    p.axis = len > 0 ? Vec3(d / len) : Vec3::UnitX();
    p.angle = 0.0;
    p.pitch = len;
    return p;
}

MorphPath arc_path(const Vec3& from, const Vec3& to, const Eigen::Matrix3d& rotation) {
    const Eigen::AngleAxisd aa(rotation);
    const double angle = aa.angle();
    // Below 0.01 rad the arc strays less than angle/8 of the move from the chord, while its
    // pivot, |chord| / angle away, would cost float32 evaluations (Blender's) their precision.
    if (!(angle > kMinArcAngle) || !std::isfinite(angle)) return straight_path(from, to);
    MorphPath p;
    p.axis = aa.axis().normalized();
    p.angle = angle;
    const Vec3 d = to - from;
    p.pitch = d.dot(p.axis);
    const Vec3 chord = d - p.pitch * p.axis;  // the move across the axis
    // The rotation by `angle` about an axis through `center` takes from to from + chord:
    // the centre lies on the chord's bisector at |chord| / (2 tan(angle / 2)).
    p.center = from + 0.5 * chord + p.axis.cross(chord) / (2.0 * std::tan(0.5 * angle));
    return p;
}

Vec3 point_on_path(const MorphPath& path, const Vec3& from, double t) {
    const Eigen::AngleAxisd turn(t * path.angle, path.axis);
    return path.center + turn * (from - path.center) + (t * path.pitch) * path.axis;
}

}  // namespace uos
