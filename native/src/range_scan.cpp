// Minimal implementation of range_scan.h (written alongside point_cloud_io.cpp; one version
// is kept at merge).
#include "uos/range_scan.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "uos/error.h"

namespace uos {

void validate_scan(RangeScan& scan, const std::string& what) {
    const std::size_t n = scan.points.size();
    if (scan.directions.size() != n || scan.view.size() != n)
        throw Error(what + ": the scan has " + std::to_string(n) + " points but " +
                    std::to_string(scan.directions.size()) + " directions and " + std::to_string(scan.view.size()) +
                    " view indices");
    for (std::size_t i = 0; i < n; ++i) {
        if (!scan.points[i].allFinite())
            throw Error(what + ": point " + std::to_string(i) + " has a NaN or infinite coordinate");
        Vec3& d = scan.directions[i];
        if (!d.allFinite())
            throw Error(what + ": the direction of point " + std::to_string(i) + " has a NaN or infinite value");
        const double len = d.norm();
        if (!(len > 0.0)) throw Error(what + ": the direction of point " + std::to_string(i) + " is zero");
        d /= len;
        const std::int32_t v = scan.view[i];
        if (v < -1 || (v >= 0 && static_cast<std::size_t>(v) >= scan.views.size()))
            throw Error(what + ": point " + std::to_string(i) + " has view index " + std::to_string(v) + " but the scan has " +
                        std::to_string(scan.views.size()) + " views");
    }
    for (std::size_t k = 0; k < scan.views.size(); ++k) {
        const ScanView& v = scan.views[k];
        if (!v.direction.allFinite() || !v.position.allFinite())
            throw Error(what + ": view " + std::to_string(k) + " has a NaN or infinite value");
    }
    if (!(scan.spacing >= 0.0))
        throw Error(what + ": the spacing " + std::to_string(scan.spacing) + " is negative or not a number");
}

Vec3 sight_line_end(const RangeScan& scan, std::size_t i, double reach) {
    const std::int32_t v = scan.view[i];
    if (v >= 0 && scan.views[static_cast<std::size_t>(v)].has_position)
        return scan.views[static_cast<std::size_t>(v)].position;
    return scan.points[i] + reach * scan.directions[i];
}

void append_scan(RangeScan& scan, const RangeScan& more) {
    const auto offset = static_cast<std::int32_t>(scan.views.size());
    scan.points.insert(scan.points.end(), more.points.begin(), more.points.end());
    scan.directions.insert(scan.directions.end(), more.directions.begin(), more.directions.end());
    scan.view.reserve(scan.view.size() + more.view.size());
    for (const std::int32_t v : more.view) scan.view.push_back(v >= 0 ? v + offset : -1);
    scan.views.insert(scan.views.end(), more.views.begin(), more.views.end());
    scan.spacing = (scan.spacing > 0.0 && more.spacing > 0.0) ? std::max(scan.spacing, more.spacing) : 0.0;
}

}  // namespace uos
