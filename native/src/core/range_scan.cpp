#include "uos/core/range_scan.h"

#include <cmath>

#include "uos/core/error.h"

namespace uos {

void validate_scan(RangeScan& scan, const std::string& what) {
    const std::size_t n = scan.points.size();
    if (scan.directions.size() != n)
        throw Error(what + ": " + std::to_string(n) + " points but " + std::to_string(scan.directions.size()) +
                    " directions");
    if (scan.view.empty()) scan.view.assign(n, -1);
    if (scan.view.size() != n)
        throw Error(what + ": " + std::to_string(n) + " points but " + std::to_string(scan.view.size()) +
                    " view indices");
    if (!(scan.spacing >= 0) || !std::isfinite(scan.spacing))
        throw Error(what + ": the scan spacing must be a finite number >= 0");
    for (std::size_t k = 0; k < scan.views.size(); ++k) {
        auto& v = scan.views[k];
        if (v.has_position) {
            if (!v.position.allFinite()) throw Error(what + ": scanner " + std::to_string(k) + " is not finite");
        } else {
            const double len = v.direction.norm();
            if (!std::isfinite(len) || !(len > 0))
                throw Error(what + ": view " + std::to_string(k) + " has a zero or non-finite direction");
            v.direction /= len;
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (!scan.points[i].allFinite())
            throw Error(what + ": point " + std::to_string(i) + " has a NaN or infinite coordinate");
        const auto v = scan.view[i];
        if (v < -1 || v >= static_cast<std::int64_t>(scan.views.size()))
            throw Error(what + ": point " + std::to_string(i) + " has view " + std::to_string(v) + " but there are " +
                        std::to_string(scan.views.size()) + " views");
        Vec3& d = scan.directions[i];
        if (!d.allFinite()) throw Error(what + ": point " + std::to_string(i) + " has a NaN or infinite direction");
        if (v >= 0 && scan.views[std::size_t(v)].has_position) {
            // Seen from a scanner: the direction is towards it (a zero direction is filled in).
            const Vec3 to_scanner = scan.views[std::size_t(v)].position - scan.points[i];
            // stableNorm: a norm of 1e200 would square to infinity and give a zero direction
            const double dist = to_scanner.stableNorm();
            if (!std::isfinite(dist))
                throw Error(what + ": point " + std::to_string(i) + " is too far from its scanner position");
            if (!(dist > 0)) throw Error(what + ": point " + std::to_string(i) + " lies at its scanner position");
            if (d.stableNorm() > 0 && (d / d.stableNorm() - to_scanner / dist).norm() > 1e-6)
                throw Error(what + ": point " + std::to_string(i) + "'s direction does not point at its scanner");
            d = to_scanner / dist;
            continue;
        }
        const double len = d.stableNorm();
        if (!(len > 0)) throw Error(what + ": point " + std::to_string(i) + " has a zero direction");
        d /= len;
    }
}

Vec3 sight_line_end(const RangeScan& scan, std::size_t i, double reach) {
    const auto v = scan.view[i];
    if (v >= 0 && scan.views[std::size_t(v)].has_position) return scan.views[std::size_t(v)].position;
    return scan.points[i] + reach * scan.directions[i];
}

void append_scan(RangeScan& scan, const RangeScan& more) {
    const bool was_empty = scan.points.empty();
    const auto offset = static_cast<std::int32_t>(scan.views.size());
    if (scan.view.size() != scan.points.size()) scan.view.resize(scan.points.size(), -1);
    scan.points.insert(scan.points.end(), more.points.begin(), more.points.end());
    scan.directions.insert(scan.directions.end(), more.directions.begin(), more.directions.end());
    for (std::size_t i = 0; i < more.points.size(); ++i)
        scan.view.push_back(i < more.view.size() && more.view[i] >= 0 ? more.view[i] + offset : -1);
    scan.views.insert(scan.views.end(), more.views.begin(), more.views.end());
    scan.spacing = was_empty ? more.spacing
                             : (scan.spacing > 0 && more.spacing > 0) ? std::max(scan.spacing, more.spacing) : 0.0;
}

}  // namespace uos
